#include <scanvdb/volume/GridMetadata.h>

#include <scanvdb/core/Version.h>

#include <cmath>

namespace scanvdb::volume {

void stampProvenance(openvdb::GridBase& grid, UpAxis up) {
    grid.insertMeta("scanvdb_version", openvdb::StringMetadata(kVersion));
    grid.insertMeta("up_axis", openvdb::StringMetadata(kUpAxisNames.name(up)));
}

void stampBuildMetadata(openvdb::GridBase& grid, const io::VolumeSource& source,
                        const BuildOptions& build, UpAxis up) {
    const io::VolumeInfo& info = source.info();
    grid.insertMeta("scanvdb_version", openvdb::StringMetadata(kVersion));
    grid.insertMeta("source", openvdb::StringMetadata(source.path()));
    grid.insertMeta("source_format", openvdb::StringMetadata(info.format));
    grid.insertMeta("source_layout", openvdb::StringMetadata(info.description));
    grid.insertMeta("source_type", openvdb::StringMetadata(io::kSampleTypeNames.name(info.type)));
    grid.insertMeta("source_dims",
                    openvdb::Vec3IMetadata(openvdb::Vec3i(info.nx, info.ny, info.nz)));
    grid.insertMeta("spacing", openvdb::Vec3DMetadata(build.spacing));
    grid.insertMeta("origin", openvdb::Vec3DMetadata(build.origin));
    grid.insertMeta("value_scale", openvdb::DoubleMetadata(build.mapping.scale));
    grid.insertMeta("value_offset", openvdb::DoubleMetadata(build.mapping.offset));
    grid.insertMeta("band_lower", openvdb::FloatMetadata(build.lower));
    grid.insertMeta("band_upper", openvdb::FloatMetadata(build.upper));
    grid.insertMeta("halo", openvdb::Int32Metadata(build.halo));
    grid.insertMeta("up_axis", openvdb::StringMetadata(kUpAxisNames.name(up)));
    if (build.indexToWorld) {
        const io::Affine& m = *build.indexToWorld;
        openvdb::Mat4d mat;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                mat(r, c) = m[std::size_t(r * 4 + c)];
        grid.insertMeta("world_frame",
                        openvdb::StringMetadata(io::kWorldFrameNames.name(build.worldFrame)));
        grid.insertMeta("index_to_world", openvdb::Mat4DMetadata(mat));
    }
    if (info.physicalValues) {
        grid.insertMeta("value_unit", openvdb::StringMetadata(info.valueUnit));
        grid.insertMeta("rescale_slope", openvdb::DoubleMetadata(info.rescaleSlope));
        grid.insertMeta("rescale_intercept", openvdb::DoubleMetadata(info.rescaleIntercept));
    }
}

void applyUpAxis(openvdb::GridBase& grid, UpAxis up) {
    if (up == UpAxis::Z)
        return;
    openvdb::math::Transform::Ptr xform = grid.transform().copy();
    xform->postRotate(-M_PI / 2.0, openvdb::math::X_AXIS);
    grid.setTransform(xform);
}

} // namespace scanvdb::volume
