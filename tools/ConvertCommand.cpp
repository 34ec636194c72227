/// @file ConvertCommand.cpp
/// @brief `scanvdb convert`: a scan (mosaic, stack, raw, .den) to a sparse .vdb.

#include "Commands.h"
#include "OptionParsing.h"
#include "Validators.h"
#include "Progress.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/core/Version.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/output/MeshWriter.h>
#include <scanvdb/output/NanoVdbWriter.h>
#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/io/StackReader.h>
#include <scanvdb/volume/VdbFile.h>
#include <scanvdb/volume/GridBuilder.h>
#include <scanvdb/volume/IsoMesh.h>
#include <scanvdb/volume/LevelSetBuilder.h>
#include <scanvdb/volume/NormalGrid.h>

#include <cmath>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace scanvdb::cli {

namespace {

struct ConvertOptions {
    std::vector<std::string> inputs;
    std::string output;
    std::string tile, tiles;
    int slices = 0, gutter = 0;
    std::string channel = "auto";
    std::string raw, rawType, endian; ///< empty: not given (u8, little)
    std::optional<std::size_t> headerBytes;
    std::string spacing = "1,1,1", origin = "0,0,0";
    std::string scale, offset;
    bool rawValues = false;
    std::string threshold = "auto";
    std::string isoRange;
    int halo = 2;
    std::string name = "density";
    std::string compression = "blosc";
    bool half = false;
    bool force = false;
    std::optional<double> levelSetIso, meshIso;
    double adaptivity = 0.0;
    std::string mesh, nanovdb;
    bool normals = false;
    std::string up = "z";
};

/// A CLI11 validator from one of the strict parsers (the message is the parser's).
const CLI::Validator kFinite(
    [](std::string& text) -> std::string {
        try {
            parseNumber(text, "value");
        } catch (const Error& e) {
            return e.what();
        }
        return {};
    },
    "FINITE");

/// --up y: the world turned so that the scan's z axis (scanvdb's up, Blender's) becomes +Y
/// (Houdini's up): (x, y, z) -> (x, z, -y), a rotation of -90 degrees about x.
void makeYUp(openvdb::GridBase& grid)
{
    openvdb::math::Transform::Ptr xform = grid.transform().copy();
    xform->postRotate(-M_PI / 2.0, openvdb::math::X_AXIS);
    grid.setTransform(xform);
}

/// The iso-value must lie where the grid keeps exact values, or the surface would follow the
/// edge of the kept region instead of the data.
void checkIsoInBand(double iso, const volume::BuildOptions& b, const std::string& option)
{
    if (iso < b.lower || iso > b.upper) {
        throw Error(option, "iso-value " + std::to_string(iso) + " lies outside the kept band [" +
                                std::to_string(b.lower) + ", " + std::to_string(b.upper) +
                                "] (widen it with --threshold or --iso-range)");
    }
}

std::string mebibytes(std::size_t bytes)
{
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.2f MiB", double(bytes) / (1024.0 * 1024.0));
    return buf;
}

/// The largest raw dimension accepted (a sanity bound: no scanner makes more).
constexpr int kMaxRawDim = 1000000;

io::SourceOptions sourceOptions(const ConvertOptions& o)
{
    io::SourceOptions s;
    s.inputs = o.inputs;
    s.channel = io::parseChannelChoice(o.channel);
    if (!o.tile.empty()) std::tie(s.mosaic.tileWidth, s.mosaic.tileHeight) = parseSize(o.tile, "--tile");
    if (!o.tiles.empty()) std::tie(s.mosaic.columns, s.mosaic.rows) = parseSize(o.tiles, "--tiles");
    s.mosaic.slices = o.slices;
    s.mosaic.gutter = o.gutter;
    if ((o.slices > 0 || o.gutter > 0) && !s.isMosaic())
        throw Error("--slices/--gutter", "only apply to a mosaic (give --tile or --tiles)");
    // Options that would be ignored are refused: the user meant something by them.
    const bool den = o.raw.empty() && o.inputs.size() == 1 &&
                     std::filesystem::path(o.inputs[0]).extension() == ".den";
    if (o.raw.empty()) {
        if (!o.rawType.empty()) throw Error("--type", "only applies with --raw X,Y,Z");
        if (!o.endian.empty()) throw Error("--endian", "only applies with --raw X,Y,Z");
        if (o.headerBytes) throw Error("--header-bytes", "only applies with --raw X,Y,Z");
    }
    if ((den || !o.raw.empty()) && o.channel != "auto")
        throw Error("--channel", std::string("only applies to colour images; ") +
                                     (den ? "a .den file" : "a raw volume") +
                                     " has one value per voxel");
    if (den && s.isMosaic())
        throw Error("--tile/--tiles", "only apply to a mosaic image; a .den file is a volume");
    if (!o.raw.empty()) {
        const auto dims = parseNumbers<3>(o.raw, "--raw");
        io::RawLayout layout;
        int* d[3] = {&layout.nx, &layout.ny, &layout.nz};
        for (int a = 0; a < 3; ++a) {
            if (dims[a] < 1 || dims[a] > kMaxRawDim || dims[a] != std::floor(dims[a]))
                throw Error("--raw", "each dimension must be a whole number from 1 to " +
                                         std::to_string(kMaxRawDim) + ", got '" + o.raw + "'");
            *d[a] = int(dims[a]);
        }
        layout.type = io::parseRawType(o.rawType.empty() ? "u8" : o.rawType);
        layout.endian = io::parseEndian(o.endian.empty() ? "little" : o.endian);
        layout.headerBytes = o.headerBytes.value_or(0);
        s.raw = layout;
    }
    return s;
}

volume::BuildOptions buildOptions(const ConvertOptions& o, const io::VolumeInfo& info)
{
    volume::BuildOptions b;
    b.gridName = o.name;
    const auto sp = parseNumbers<3>(o.spacing, "--spacing");
    const auto org = parseNumbers<3>(o.origin, "--origin");
    b.spacing = openvdb::Vec3d(sp[0], sp[1], sp[2]);
    b.origin = openvdb::Vec3d(org[0], org[1], org[2]);

    const bool customMapping = o.rawValues || !o.scale.empty() || !o.offset.empty();
    if (o.rawValues && (!o.scale.empty() || !o.offset.empty()))
        throw Error("--raw-values", "excludes --scale and --offset");
    b.mapping = o.rawValues ? volume::ValueMapping{} : volume::defaultMapping(info.type);
    if (!o.scale.empty()) b.mapping.scale = parseNumber(o.scale, "--scale");
    if (!o.offset.empty()) b.mapping.offset = parseNumber(o.offset, "--offset");
    if (b.mapping.scale == 0.0) throw Error("--scale", "must not be zero");

    if (!o.isoRange.empty()) {
        if (o.threshold != "auto") throw Error("--iso-range", "excludes --threshold");
        const auto r = parseNumbers<2>(o.isoRange, "--iso-range");
        if (r[0] > r[1]) throw Error("--iso-range", "needs A <= B, got '" + o.isoRange + "'");
        b.lower = float(r[0]);
        b.upper = float(r[1]);
    } else if (o.threshold == "auto") {
        // Integer scans mapped to [0,1] (the default) drop values below 5% of full scale: the
        // MRI sample's air noise (1-5 of 255) stays out. Physical units and float data have no
        // safe universal cut, so they keep every voxel unless --threshold is given.
        if (io::isIntegerType(info.type) && !customMapping) b.lower = 0.05f;
    } else if (o.threshold != "none") {
        b.lower = float(parseNumber(o.threshold, "--threshold"));
    }
    b.halo = o.halo;
    return b;
}

void runConvert(const ConvertOptions& o)
{
    const io::SourceOptions srcOpt = sourceOptions(o);
    auto source = io::openSource(srcOpt);
    if (o.inputs.size() > 1 && !srcOpt.raw && !srcOpt.isMosaic() &&
        io::listStackFiles(o.inputs) != o.inputs)
        std::cerr << "scanvdb: note: slice files are read in name order (natural: s2 before "
                     "s10), not in the order given\n";
    const io::VolumeInfo& info = source->info();
    volume::BuildOptions build = buildOptions(o, info);
    const volume::Compression compression = volume::parseCompression(o.compression);
    volume::requireCompression(compression);

    const std::optional<double> meshIso = o.meshIso ? o.meshIso : o.levelSetIso;
    if (!o.mesh.empty() && !meshIso)
        throw Error("--mesh", "needs an iso-value: give --mesh-iso or --levelset");
    if (o.meshIso && o.mesh.empty()) throw Error("--mesh-iso", "only applies with --mesh");
    if (!o.mesh.empty()) output::meshFormatFromPath(o.mesh);
    if (o.levelSetIso) checkIsoInBand(*o.levelSetIso, build, "--levelset");
    if (meshIso && !o.mesh.empty()) checkIsoInBand(*meshIso, build, "--mesh-iso");

    // Claim every output before spending time on the conversion; they appear together at
    // the end, or not at all.
    if (std::filesystem::path(o.output).extension() != ".vdb")
        throw Error(o.output, "the output must be a .vdb file");
    if (!o.nanovdb.empty() && std::filesystem::path(o.nanovdb).extension() != ".nvdb")
        throw Error(o.nanovdb, "a NanoVDB output must be a .nvdb file (--nanovdb)");
    core::OutputSet outputs(o.force);
    core::PendingOutput& vdbOut = outputs.add(o.output);
    core::PendingOutput* meshOut = o.mesh.empty() ? nullptr : &outputs.add(o.mesh);
    core::PendingOutput* nanoOut = o.nanovdb.empty() ? nullptr : &outputs.add(o.nanovdb);

    ProgressBar bar("converting");
    build.progress = [&bar](int done, int total) { bar.update(done, total); };
    volume::BuildReport report;
    openvdb::FloatGrid::Ptr grid = volume::buildGrid(*source, build, &report);
    grid->setSaveFloatAsHalf(o.half);

    grid->insertMeta("scanvdb_version", openvdb::StringMetadata(kVersion));
    grid->insertMeta("source", openvdb::StringMetadata(source->path()));
    grid->insertMeta("source_format", openvdb::StringMetadata(info.format));
    grid->insertMeta("source_layout", openvdb::StringMetadata(info.description));
    grid->insertMeta("source_type", openvdb::StringMetadata(io::sampleTypeName(info.type)));
    grid->insertMeta("source_dims", openvdb::Vec3IMetadata(openvdb::Vec3i(info.nx, info.ny, info.nz)));
    grid->insertMeta("spacing", openvdb::Vec3DMetadata(build.spacing));
    grid->insertMeta("origin", openvdb::Vec3DMetadata(build.origin));
    grid->insertMeta("value_scale", openvdb::DoubleMetadata(build.mapping.scale));
    grid->insertMeta("value_offset", openvdb::DoubleMetadata(build.mapping.offset));
    grid->insertMeta("band_lower", openvdb::FloatMetadata(build.lower));
    grid->insertMeta("band_upper", openvdb::FloatMetadata(build.upper));
    grid->insertMeta("halo", openvdb::Int32Metadata(build.halo));
    grid->insertMeta("up_axis", openvdb::StringMetadata(o.up));
    if (o.up == "y") makeYUp(*grid);

    openvdb::GridPtrVec grids{grid};
    std::vector<openvdb::FloatGrid::ConstPtr> nanoGrids{grid};
    std::string extra;
    if (o.levelSetIso) {
        volume::LevelSetOptions ls;
        ls.iso = float(*o.levelSetIso);
        openvdb::FloatGrid::Ptr surface = volume::buildLevelSet(*grid, ls);
        surface->setSaveFloatAsHalf(o.half);
        surface->insertMeta("scanvdb_version", openvdb::StringMetadata(kVersion));
        surface->insertMeta("up_axis", openvdb::StringMetadata(o.up));
        grids.push_back(surface);
        nanoGrids.push_back(surface);
        char buf[160];
        std::snprintf(buf, sizeof(buf), "grid 'surface': level set of iso %g, %llu active voxels, "
                      "voxel %g, half width %g voxels\n", ls.iso,
                      (unsigned long long)surface->activeVoxelCount(), surface->voxelSize()[0],
                      ls.halfWidth);
        extra += buf;
    }
    if (o.normals) {
        openvdb::Vec3SGrid::Ptr normals = volume::buildNormalGrid(*grid);
        normals->setSaveFloatAsHalf(o.half);
        grids.push_back(normals);
        char buf[120];
        std::snprintf(buf, sizeof(buf), "grid 'normal': outward unit normals, %llu active voxels\n",
                      (unsigned long long)normals->activeVoxelCount());
        extra += buf;
    }
    if (!o.mesh.empty()) {
        const volume::IsoMesh mesh = volume::extractIsoMesh(*grid, float(*meshIso), o.adaptivity);
        output::MeshWriteOptions mo;
        // OBJ is Y-up: a Z-up world goes in as (x, z, -y), a Y-up world (--up y) as it is.
        mo.zUpToYUp = output::meshFormatFromPath(o.mesh) == output::MeshFormat::Obj && o.up == "z";
        mo.comment = std::string("scanvdb ") + kVersion + " iso " + std::to_string(*meshIso) +
                     " of " + source->path();
        output::writeMesh(*meshOut, mesh, mo);
        char buf[160];
        std::snprintf(buf, sizeof(buf), "mesh: %zu vertices, %zu faces at iso %g -> %s\n",
                      mesh.points.size(), mesh.faceCount(), *meshIso, o.mesh.c_str());
        extra += buf;
    }
    if (!o.nanovdb.empty()) {
        output::writeNanoVdb(*nanoOut, nanoGrids);
        extra += "nanovdb: " + std::to_string(nanoGrids.size()) + " float grid(s) -> " +
                 o.nanovdb + "\n";
    }

    openvdb::MetaMap fileMeta;
    fileMeta.insertMeta("creator", openvdb::StringMetadata(std::string("scanvdb ") + kVersion));
    volume::writeVdb(vdbOut, grids, fileMeta, compression);
    outputs.commit();

    const double total = double(info.sliceVoxels()) * info.nz;
    std::printf("%s: %s %dx%dx%d %s (%s) -> %s\n", source->path().c_str(), info.format.c_str(),
                info.nx, info.ny, info.nz, io::sampleTypeName(info.type), info.description.c_str(),
                o.output.c_str());
    std::printf("grid '%s': %llu active voxels (%.1f%% of %.0f), %llu leaves, %llu active tiles, "
                "values [%g, %g], background %g\n",
                build.gridName.c_str(), (unsigned long long)report.activeVoxels,
                100.0 * double(report.activeVoxels) / total, total,
                (unsigned long long)report.leafNodes, (unsigned long long)report.activeTiles,
                report.minValue, report.maxValue, report.background);
    std::printf("memory %s = %.1f%% of dense (%s); converted in %.3f s\n",
                mebibytes(report.memoryBytes).c_str(),
                100.0 * double(report.memoryBytes) / double(report.denseBytes),
                mebibytes(report.denseBytes).c_str(), report.seconds);
    std::fputs(extra.c_str(), stdout);
}

} // namespace

void addConvertCommand(CLI::App& app)
{
    auto opt = std::make_shared<ConvertOptions>();
    CLI::App* cmd = app.add_subcommand("convert", "Convert a scan (mosaic, slice stack, raw, .den) "
                                                  "to a sparse OpenVDB float grid");
    cmd->add_option("input", opt->inputs, "Mosaic image, slice directory, slice files (sorted "
                                          "by name, numbers by value, like a directory), raw "
                                          "or .den file")
        ->required();
    cmd->add_option("-o,--output", opt->output, "Output .vdb file")->required();
    auto* mosaic = cmd->add_option_group("mosaic", "Slice mosaic layout");
    mosaic->add_option("--tile", opt->tile, "Tile size WxH in pixels");
    mosaic->add_option("--tiles", opt->tiles, "Tile counts COLSxROWS");
    mosaic->add_option("--slices", opt->slices, "Number of slices (a last row that is not full)")
        ->check(wholeNumberIn(1, 1000000));
    mosaic->add_option("--gutter", opt->gutter, "Pixels between adjacent tiles")
        ->check(wholeNumberIn(0, 1000000));
    cmd->add_option("--channel", opt->channel, "Channel of colour images: r, g, b, a or luma "
                                               "(default: the gray channel, luma for RGB)")
        ->check(CLI::IsMember({"auto", "r", "g", "b", "a", "luma"}));
    auto* raw = cmd->add_option_group("raw", "Raw volume");
    raw->add_option("--raw", opt->raw, "Raw volume dimensions X,Y,Z");
    raw->add_option("--type", opt->rawType, "Raw sample type (default u8)")
        ->check(CLI::IsMember({"u8", "u16", "i16", "f32"}));
    raw->add_option("--endian", opt->endian, "Raw byte order (default little)")->check(CLI::IsMember({"little", "big"}));
    raw->add_option("--header-bytes", opt->headerBytes, "Bytes to skip before the samples");
    cmd->add_option("--spacing", opt->spacing, "Voxel size SX,SY,SZ in world units (e.g. mm)");
    cmd->add_option("--origin", opt->origin, "World position X,Y,Z of voxel (0,0,0)");
    cmd->add_option("--scale", opt->scale, "value = stored * scale + offset (default: 1/type max for integers)");
    cmd->add_option("--offset", opt->offset, "value = stored * scale + offset (default 0)");
    cmd->add_flag("--raw-values", opt->rawValues, "Keep stored values (e.g. Hounsfield units)");
    cmd->add_option("--threshold", opt->threshold,
                    "Values below T become inactive (with a halo); 'none' keeps all; default "
                    "'auto': 0.05 for integer scans mapped to [0,1], none otherwise");
    cmd->add_option("--iso-range", opt->isoRange, "Keep only what iso-values in [A,B] need: A,B");
    cmd->add_option("--halo", opt->halo, "Voxel rings kept around the band (see docs)")
        ->check(CLI::Range(0, 8));
    cmd->add_option("--name", opt->name, "Grid name")->capture_default_str();
    cmd->add_option("--compression", opt->compression,
                    "blosc or none (zip: refused, OpenVDB drops it for fog volumes and level sets)")
        ->check(CLI::IsMember({"blosc", "zip", "none"}))
        ->capture_default_str();
    cmd->add_flag("--half", opt->half, "Save values as half float (half the file)");
    cmd->add_flag("-f,--force", opt->force, "Overwrite existing outputs");
    auto* interchange = cmd->add_option_group("interchange", "Grids and files for Blender, Houdini "
                                                             "and GPU renderers (docs/INTERCHANGE.md)");
    interchange->add_option("--levelset", opt->levelSetIso,
                            "Add the level set 'surface' (negative inside) of iso-value ISO")
        ->check(kFinite);
    interchange->add_option("--mesh", opt->mesh, "Write the iso-surface as a mesh (.obj or .ply)");
    interchange->add_option("--mesh-iso", opt->meshIso, "Iso-value of --mesh (default: --levelset's)")
        ->check(kFinite);
    interchange->add_option("--adaptivity", opt->adaptivity,
                            "Mesh simplification: 0 keeps every voxel's quad, 1 merges most")
        ->check(numberIn(0.0, 1.0))
        ->capture_default_str();
    interchange->add_option("--nanovdb", opt->nanovdb, "Also write the float grids as NanoVDB (.nvdb)");
    interchange->add_flag("--normals", opt->normals,
                          "Add the Vec3 grid 'normal': outward unit normals -grad/|grad| (world)");
    interchange->add_option("--up", opt->up, "World up axis: z (scanvdb, Blender) or y (Houdini; "
                                             "turns the world so the scan's z becomes +Y)")
        ->check(CLI::IsMember({"z", "y"}))
        ->capture_default_str();
    cmd->footer("Examples:\n"
                "  scanvdb convert skull.png --tile 256x256 --slices 100 -o skull.vdb\n"
                "  scanvdb convert slices/ --spacing 0.5,0.5,2.5 -o ct.vdb\n"
                "  scanvdb convert ct.raw --raw 512,512,300 --type i16 --raw-values "
                "--threshold -500 -o ct.vdb\n"
                "  scanvdb convert brainsmall.den -o head.vdb\n"
                "  scanvdb convert brainsmall.den --levelset 0.3 --mesh head.obj --nanovdb "
                "head.nvdb --normals -o head.vdb");
    cmd->callback([opt] { runConvert(*opt); });
}

} // namespace scanvdb::cli
