#include <scanvdb/store/VdbFile.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/store/VdbCheck.h>
#include <scanvdb/store/VdbChecksum.h>

#include <openvdb/io/File.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/Stream.h>

#include <mutex>
#include <sstream>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>

namespace scanvdb::store {

namespace {

/// OpenVDB's file writer streams into a std::ofstream whose failures it never checks (a full
/// disk gave a short file and no error). Archive's seekable stream writer is the same code
/// (grid offsets included, as io::File writes them) and takes any std::ostream: it gets the
/// checked stream of a core::CheckedFile.
class StreamArchive : public openvdb::io::Archive {
public:
    void writeTo(std::ostream& os, const openvdb::GridPtrVec& grids,
                 const openvdb::MetaMap& meta) const {
        openvdb::io::Archive::write(os, grids, /*seekable=*/true, meta);
    }
};

std::size_t writtenSize(const openvdb::GridPtrVec& grids, uint32_t codec) {
    std::ostringstream os(std::ios::binary);
    StreamArchive archive;
    archive.setCompression(codec);
    archive.writeTo(os, grids, openvdb::MetaMap());
    return os.str().size();
}

/// Whether OpenVDB zips the grids scanvdb writes. It does not: its archive writer drops the
/// zip codec for fog volumes and level sets (a two-level test volume: 185 KB with zip or
/// without as a fog volume, 27 KB with zip as an unclassed grid), and every grid scanvdb
/// writes beside the normals is one of those. Measured once, on a fog volume of two values,
/// so that an OpenVDB that zips them is used as such.
bool zipCompresses() {
    static std::once_flag once;
    static bool works = false;
    std::call_once(once, [] {
        openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.f);
        auto acc = grid->getAccessor();
        for (int i = 0; i < 32; ++i)
            for (int j = 0; j < 32; ++j)
                for (int k = 0; k < 32; ++k)
                    acc.setValue(openvdb::Coord(i, j, k), float((i + j + k) % 2));
        grid->setGridClass(openvdb::GRID_FOG_VOLUME);
        const openvdb::GridPtrVec grids{grid};
        const uint32_t plain = openvdb::io::COMPRESS_ACTIVE_MASK;
        works =
            writtenSize(grids, plain | openvdb::io::COMPRESS_ZIP) < writtenSize(grids, plain) / 2;
    });
    return works;
}

} // namespace

void requireCompression(Compression compression) {
    if (compression == Compression::Zip && !zipCompresses())
        throw ParameterError("compression", "zip is not available: OpenVDB writes fog volumes and "
                                            "level sets without it (it drops the codec for those "
                                            "grid classes); use blosc or none");
}

void writeVdb(core::PendingOutput& out, const openvdb::GridPtrVec& grids,
              const openvdb::MetaMap& fileMeta, Compression compression) {
    openvdb::initialize(); // idempotent; library users need not remember it
    requireCompression(compression);
    const std::string name = out.target().string();
    core::CheckedFile& file = out.open();
    try {
        StreamArchive archive;
        uint32_t codec = openvdb::io::COMPRESS_ACTIVE_MASK;
        if (compression == Compression::Blosc)
            codec |= openvdb::io::COMPRESS_BLOSC;
        if (compression == Compression::Zip)
            codec |= openvdb::io::COMPRESS_ZIP;
        archive.setCompression(codec);
        // The checksum covers the whole file, so a placeholder is written, the sum computed
        // over the written bytes and stamped in place; then the file is synced, once.
        openvdb::MetaMap meta(fileMeta);
        meta.removeMeta(kChecksumMetaName);
        meta.insertMeta(kChecksumMetaName, openvdb::StringMetadata(checksumPlaceholder()));
        // Each grid records the range of its values, measured now (volume/ValueRange.h), on
        // a copy that shares its tree: the caller's grid is left as it was.
        openvdb::GridPtrVec stamped;
        stamped.reserve(grids.size());
        for (const openvdb::GridBase::Ptr& grid : grids) {
            openvdb::GridBase::Ptr copy = grid ? grid->copyGrid() : grid;
            if (copy)
                volume::stampValueRange(*copy);
            stamped.push_back(std::move(copy));
        }
        archive.writeTo(file.stream(), stamped, meta);
        file.stream().flush(); // every byte in the file (not yet on disk) for the sum
        const VdbChecksumStamp stamp = vdbChecksumStamp(out.tempPath(), name);
        file.pwrite(stamp.value.data(), stamp.value.size(), std::int64_t(stamp.offset));
    } catch (const Error&) {
        throw; // the checked file's own message: the failed write
    } catch (const std::exception& e) {
        if (file.failed())
            out.finish(); // throws the underlying write error
        throw Error(name, std::string("cannot write VDB: ") + e.what());
    }
    out.finish();
}

void writeVdb(const std::filesystem::path& path, const openvdb::GridPtrVec& grids,
              const openvdb::MetaMap& fileMeta, const VdbWriteOptions& options) {
    requireCompression(options.compression);
    core::OutputSet outputs(options.overwrite);
    writeVdb(outputs.add(path), grids, fileMeta, options.compression);
    outputs.commit();
}

namespace {

[[noreturn]] void readFailure(const std::filesystem::path& path, const std::exception& e) {
    const std::string what = e.what();
    if (dynamic_cast<const openvdb::Exception*>(&e) &&
        (what.find("not a VDB file") != std::string::npos ||
         what.find("magic number") != std::string::npos))
        throw Error(path.string(), "not a VDB file");
    throw Error(path.string(), "cannot read VDB (corrupt or truncated?): " + what);
}

/// Opens @a path through OpenVDB, mapped rather than copied, runs @a body on the open file and
/// closes it. OpenVDB's exceptions become one scanvdb::Error naming the file; scanvdb's pass.
template <typename Body>
void withVdbFile(const std::filesystem::path& path, bool delayLoad, Body&& body) {
    try {
        openvdb::io::File file(path.string());
        file.setCopyMaxBytes(0);
        file.open(delayLoad);
        body(file);
        file.close();
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        readFailure(path, e);
    }
}

} // namespace

openvdb::GridPtrVec readVdb(const std::filesystem::path& path, VdbCheckSummary* check) {
    openvdb::initialize();
    core::requireReadable(path);
    // OpenVDB trusts every size in the file: check them all first
    const VdbCheckSummary summary = checkVdbFile(path);
    if (check)
        *check = summary;
    openvdb::GridPtrVec grids;
    // Read everything now: errors surface here, not mid-render.
    withVdbFile(path, /*delayLoad=*/false, [&grids](openvdb::io::File& file) {
        if (openvdb::GridPtrVecPtr all = file.getGrids())
            grids = *all;
    });
    return grids;
}

FloatGridRead readVdbFloatGrid(const std::filesystem::path& path, const std::string& name,
                               LeafLoading loading) {
    openvdb::initialize();
    core::requireReadable(path);
    // OpenVDB trusts every size in the file: check them all first. The check also proves that
    // the bytes, the recorded range among them, are those scanvdb wrote.
    const VdbCheckSummary check = checkVdbFile(path);
    // Choose from the descriptors (metadata and an empty tree of each grid's type), then read
    // only the chosen grid: its leaves left on disk when the file's record of its range can be
    // trusted, for a reader that must know the range before it reads a voxel.
    std::string chosen;
    std::optional<volume::ValueRange> recorded;
    withVdbFile(path, /*delayLoad=*/false, [&](openvdb::io::File& file) {
        openvdb::GridPtrVecPtr heads = file.readAllGridMetadata();
        const openvdb::FloatGrid::Ptr head =
            findFloatGrid(heads ? *heads : openvdb::GridPtrVec(), name, path);
        chosen = head->getName();
        if (check.checksummed)
            recorded = volume::recordedValueRange(*head);
    });
    openvdb::GridBase::Ptr grid;
    withVdbFile(path, /*delayLoad=*/recorded.has_value() && loading == LeafLoading::WhenTouched,
                [&](openvdb::io::File& file) { grid = file.readGrid(chosen); });
    FloatGridRead read;
    read.grid = openvdb::gridPtrCast<openvdb::FloatGrid>(grid);
    if (!read.grid)
        throw Error(path.string(), "cannot read VDB: the chosen grid did not read as a float grid");
    read.range = recorded;
    return read;
}

VdbOutline readVdbOutline(const std::filesystem::path& path) {
    openvdb::initialize();
    core::requireReadable(path);
    VdbOutline out;
    // The counts and boxes come from the check's walk of the node masks; OpenVDB then reads
    // only each grid's metadata and transform (its own topology read of a large tree, a node
    // and a shared file handle per leaf, took several times longer than the walk).
    out.check = checkVdbFile(path, VdbCheckDepth::Structure);
    // OpenVDB returns the grids ordered by name (a multimap; equal names in file order).
    std::vector<std::size_t> order(out.check.gridCounts.size());
    std::vector<std::string> names;
    for (std::size_t i = 0; i < order.size(); ++i) {
        order[i] = i;
        names.push_back(
            openvdb::io::GridDescriptor::stripSuffix(out.check.gridCounts[i].storedName));
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return names[a] < names[b]; });
    withVdbFile(path, /*delayLoad=*/true, [&](openvdb::io::File& file) {
        openvdb::GridPtrVecPtr all = file.readAllGridMetadata();
        const std::size_t n = all ? all->size() : 0;
        if (n != order.size())
            throw Error(path.string(), "OpenVDB reads " + std::to_string(n) +
                                           " grids where the check walked " +
                                           std::to_string(order.size()));
        for (std::size_t i = 0; i < n; ++i) {
            const openvdb::GridBase::Ptr& g = (*all)[i];
            if (!g)
                continue;
            if (names[order[i]] != g->getName())
                throw Error(path.string(), "OpenVDB reads grid '" + g->getName() +
                                               "' where the check walked another");
            const VdbGridCounts& c = out.check.gridCounts[order[i]];
            VdbGridOutline o;
            o.activeVoxels = c.activeVoxels;
            o.leaves = c.leaves;
            if (!c.empty)
                o.activeBox = openvdb::CoordBBox(openvdb::Coord(c.min[0], c.min[1], c.min[2]),
                                                 openvdb::Coord(c.max[0], c.max[1], c.max[2]));
            if (const auto mem = g->getMetadata<openvdb::Int64Metadata>("file_mem_bytes"))
                o.memBytes = std::uint64_t(std::max<std::int64_t>(0, mem->value()));
            o.grid = g;
            out.grids.push_back(std::move(o));
        }
    });
    return out;
}

openvdb::FloatGrid::Ptr findFloatGrid(const openvdb::GridPtrVec& grids, const std::string& name,
                                      const std::filesystem::path& path) {
    std::string held;
    openvdb::FloatGrid::Ptr firstFloat, density;
    for (const auto& g : grids) {
        if (!g)
            continue;
        held += (held.empty() ? "" : ", ") + g->getName() + " (" + g->valueType() + ")";
        auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
        if (!name.empty() && g->getName() == name) {
            if (!f)
                throw Error(path.string(),
                            "grid '" + name + "' is " + g->valueType() + ", not a float grid");
            return f;
        }
        if (f && !firstFloat)
            firstFloat = f;
        if (f && g->getName() == "density" && !density)
            density = f;
    }
    if (held.empty())
        held = "none";
    if (!name.empty())
        throw Error(path.string(), "has no grid named '" + name + "' (grids: " + held + ")");
    if (density)
        return density;
    if (firstFloat)
        return firstFloat;
    throw Error(path.string(), "has no float grid (grids: " + held + ")");
}

} // namespace scanvdb::store
