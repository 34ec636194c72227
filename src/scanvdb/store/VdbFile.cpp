#include <scanvdb/store/VdbFile.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/AtomicOutput.h>

#include <openvdb/io/File.h>

#include <cstdint>
#include <fstream>

namespace scanvdb::store {

namespace {

/// Walks the header, file metadata and grid descriptors of a VDB file written with grid
/// offsets (every openvdb::io::File) and checks each length and offset against the file size.
/// OpenVDB 10.0.1 does not: on a truncated file its string reader sizes a string from an
/// uninitialised length and allocates gigabytes, or loops; so a truncated or corrupt file is
/// refused here first. Files in formats this walk does not know are left to OpenVDB.
void checkVdbStructure(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    in.seekg(0, std::ios::end);
    const std::int64_t size = in.tellg();
    in.seekg(0);
    auto fail = [&](const std::string& what) {
        throw Error(path.string(), "cannot read VDB (corrupt or truncated?): " + what);
    };
    auto readU32 = [&](const char* what) {
        std::uint32_t v = 0;
        if (!in.read(reinterpret_cast<char*>(&v), 4)) fail(std::string("file ends in the ") + what);
        return v;
    };
    auto skip = [&](std::int64_t bytes, const char* what) {
        if (bytes < 0 || std::int64_t(in.tellg()) + bytes > size)
            fail(std::string(what) + " runs past the end of the file");
        in.seekg(bytes, std::ios::cur);
    };
    std::int64_t magic = 0;
    if (!in.read(reinterpret_cast<char*>(&magic), 8) || magic != openvdb::OPENVDB_MAGIC)
        throw Error(path.string(), "not a VDB file");
    const std::uint32_t version = readU32("header");
    if (version < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION ||
        version > openvdb::OPENVDB_FILE_VERSION) {
        return;
    }
    readU32("header");
    readU32("header");
    char hasOffsets = 0;
    if (!in.read(&hasOffsets, 1)) fail("file ends in the header");
    if (!hasOffsets) return;
    skip(36, "the header's UUID");
    const std::uint32_t metaCount = readU32("file metadata");
    for (std::uint32_t m = 0; m < metaCount; ++m) {
        skip(readU32("file metadata"), "a metadata name");
        skip(readU32("file metadata"), "a metadata type");
        skip(readU32("file metadata"), "a metadata value");
    }
    const std::uint32_t gridCount = readU32("grid table");
    if (gridCount > std::uint32_t(size)) fail("impossible grid count " + std::to_string(gridCount));
    for (std::uint32_t g = 0; g < gridCount; ++g) {
        for (const char* field : {"a grid name", "a grid type", "a grid instance name"})
            skip(readU32("grid table"), field);
        std::int64_t pos[3];
        if (!in.read(reinterpret_cast<char*>(pos), sizeof(pos))) fail("file ends in the grid table");
        if (!(pos[0] <= pos[1] && pos[1] <= pos[2] && pos[0] >= std::int64_t(in.tellg())))
            fail("grid " + std::to_string(g) + " has inconsistent offsets");
        if (pos[2] > size) {
            fail("grid " + std::to_string(g) + " ends at byte " + std::to_string(pos[2]) +
                 " of a " + std::to_string(size) + "-byte file");
        }
        in.seekg(pos[2]);
    }
}

} // namespace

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
        file.write(grids, fileMeta);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw Error(path.string(), std::string("cannot write VDB: ") + e.what());
    }
    out.commit();
}

openvdb::GridPtrVec readVdb(const std::filesystem::path& path)
{
    openvdb::initialize();
    core::requireReadable(path);
    checkVdbStructure(path);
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

} // namespace scanvdb::store
