#include <scanvdb/volume/VdbFile.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/AtomicOutput.h>
#include <scanvdb/volume/VdbCheck.h>

#include <openvdb/io/File.h>

namespace scanvdb::volume {

Compression parseCompression(const std::string& name)
{
    if (name == "blosc") return Compression::Blosc;
    if (name == "zip") return Compression::Zip;
    if (name == "none") return Compression::None;
    throw ParameterError("compression", "unknown compression '" + name + "' (blosc, zip or none)");
}

void writeVdb(const std::filesystem::path& path, const openvdb::GridPtrVec& grids,
              const openvdb::MetaMap& fileMeta, const VdbWriteOptions& options)
{
    openvdb::initialize(); // idempotent; library users need not remember it
    core::AtomicOutput out(path, options.overwrite);
    try {
        openvdb::io::File file(out.tempPath().string());
        uint32_t codec = openvdb::io::COMPRESS_ACTIVE_MASK;
        if (options.compression == Compression::Blosc) codec |= openvdb::io::COMPRESS_BLOSC;
        if (options.compression == Compression::Zip) codec |= openvdb::io::COMPRESS_ZIP;
        file.setCompression(codec);
        // The checksum covers the finished file, so it is stamped in place afterwards.
        openvdb::MetaMap meta(fileMeta);
        meta.removeMeta(kChecksumMetaName);
        meta.insertMeta(kChecksumMetaName, openvdb::StringMetadata(checksumPlaceholder()));
        file.write(grids, meta);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw Error(path.string(), std::string("cannot write VDB: ") + e.what());
    }
    stampVdbChecksum(out.tempPath(), path.string());
    out.commit();
}

openvdb::GridPtrVec readVdb(const std::filesystem::path& path)
{
    openvdb::initialize();
    core::requireReadable(path);
    checkVdbFile(path); // OpenVDB trusts every size in the file: check them all first
    openvdb::GridPtrVec grids;
    try {
        openvdb::io::File file(path.string());
        file.setCopyMaxBytes(0); // read everything now: errors surface here, not mid-render
        file.open(/*delayLoad=*/false);
        openvdb::GridPtrVecPtr all = file.getGrids();
        file.close();
        if (all) grids = *all;
    } catch (const openvdb::Exception& e) {
        std::string what = e.what();
        if (what.find("not a VDB file") != std::string::npos ||
            what.find("magic number") != std::string::npos)
            throw Error(path.string(), "not a VDB file");
        throw Error(path.string(), "cannot read VDB (corrupt or truncated?): " + what);
    } catch (const std::exception& e) {
        throw Error(path.string(), std::string("cannot read VDB (corrupt or truncated?): ") +
                                       e.what());
    }
    return grids;
}

openvdb::FloatGrid::Ptr findFloatGrid(const openvdb::GridPtrVec& grids, const std::string& name,
                                      const std::filesystem::path& path)
{
    std::string held;
    openvdb::FloatGrid::Ptr firstFloat, density;
    for (const auto& g : grids) {
        if (!g) continue;
        held += (held.empty() ? "" : ", ") + g->getName() + " (" + g->valueType() + ")";
        auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
        if (!name.empty() && g->getName() == name) {
            if (!f) throw Error(path.string(), "grid '" + name + "' is " + g->valueType() +
                                                   ", not a float grid");
            return f;
        }
        if (f && !firstFloat) firstFloat = f;
        if (f && g->getName() == "density" && !density) density = f;
    }
    if (held.empty()) held = "none";
    if (!name.empty())
        throw Error(path.string(), "has no grid named '" + name + "' (grids: " + held + ")");
    if (density) return density;
    if (firstFloat) return firstFloat;
    throw Error(path.string(), "has no float grid (grids: " + held + ")");
}

} // namespace scanvdb::volume
