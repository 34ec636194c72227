#pragma once

/// @file VdbFile.h
/// @brief Reading and writing .vdb files with clear errors and atomic output.

#include <openvdb/openvdb.h>
#include <scanvdb/core/NameTable.h>
#include <scanvdb/store/VdbCheck.h>
#include <scanvdb/volume/ValueRange.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace scanvdb::core {
class PendingOutput;
}

namespace scanvdb::store {

enum class Compression { Blosc, Zip, None };

inline constexpr core::NameTable<Compression, 3> kCompressionNames{
    "compression",
    "compression",
    {{{Compression::Blosc, "blosc"}, {Compression::Zip, "zip"}, {Compression::None, "none"}}}};

struct VdbWriteOptions {
    Compression compression = Compression::Blosc;
    bool overwrite = false;
};

/// Throws scanvdb::ParameterError("compression") when OpenVDB would not honour @a compression:
/// zip, which its writer drops for fog volumes and level sets (the file would be raw).
void requireCompression(Compression compression);

/// Writes @a grids into @a out (every write checked; see core::OutputSet). Grids keep their
/// own metadata (and their save-as-half flag); file-level metadata is @a fileMeta.
void writeVdb(core::PendingOutput& out, const openvdb::GridPtrVec& grids,
              const openvdb::MetaMap& fileMeta, Compression compression);

/// Writes @a grids to @a path through a temporary file. Grids keep their own metadata (and
/// their save-as-half flag); file-level metadata is @a fileMeta.
void writeVdb(const std::filesystem::path& path, const openvdb::GridPtrVec& grids,
              const openvdb::MetaMap& fileMeta, const VdbWriteOptions& options);

/// Reads every grid of a .vdb file, every voxel in memory, after checkVdbFile() checked every
/// byte (and scanvdb's checksum; @a check, when given, receives what it found). Throws
/// scanvdb::Error naming the file when it is missing, not a VDB file, truncated or corrupt.
openvdb::GridPtrVec readVdb(const std::filesystem::path& path, VdbCheckSummary* check = nullptr);

/// When readVdbFloatGrid() decodes the leaves of a file that records its range.
enum class LeafLoading {
    /// As they are first read (a render that reaches part of the grid).
    WhenTouched,
    /// All at once, now (a caller that reads every voxel anyway: a coarse copy).
    Now
};

/// A float grid as readVdbFloatGrid() read it.
struct FloatGridRead {
    openvdb::FloatGrid::Ptr grid;
    /// The smallest and largest of its values (volume/ValueRange.h), all finite, when the file
    /// records them and its checksum proves it is the file scanvdb wrote. Then, with
    /// LeafLoading::WhenTouched, the grid's leaf buffers were left on disk: each is decoded from
    /// the memory-mapped file when first read (OpenVDB's delayed loading; the mapping lives as
    /// long as the grid). Unset: the file records no range it can trust, and every voxel was
    /// read.
    std::optional<volume::ValueRange> range;
};

/// The float grid findFloatGrid() would choose (by @a name, else "density", else the first),
/// after checkVdbFile() checked every byte of the file (and scanvdb's checksum), with only that
/// grid read: a render of a file with other grids (a colour grid beside the density) holds none
/// of them. Its voxels are read when they are first touched if the file records their range
/// (see FloatGridRead) and @a loading allows, else now. Throws scanvdb::Error naming the file
/// as readVdb() does.
FloatGridRead readVdbFloatGrid(const std::filesystem::path& path, const std::string& name = {},
                               LeafLoading loading = LeafLoading::WhenTouched);

/// One grid of a file as readVdbOutline() reads it: all but its voxel values.
struct VdbGridOutline {
    /// The grid's name, class, transform and metadata, with an empty tree of its type.
    openvdb::GridBase::Ptr grid;
    std::uint64_t activeVoxels = 0;
    std::uint64_t leaves = 0;
    openvdb::CoordBBox activeBox; ///< of the active voxels and tiles; empty when none
    /// Bytes the tree takes with every leaf loaded, as the writer recorded them (OpenVDB's
    /// file_mem_bytes); 0 when the file does not say.
    std::uint64_t memBytes = 0;
};

struct VdbOutline {
    std::vector<VdbGridOutline> grids;
    VdbCheckSummary check;
};

/// Reads every grid of a .vdb file without its voxel values, through OpenVDB's delayed-load
/// read of the memory-mapped file: only the header, the metadata and the node topology are
/// read (a small part of a large file), after checkVdbFile() checked them at
/// VdbCheckDepth::Structure. No leaf buffer is decoded, and the checksum is not verified (it
/// covers every byte). Throws scanvdb::Error as readVdb() does.
VdbOutline readVdbOutline(const std::filesystem::path& path);

/// The float grid named @a name, or when @a name is empty the grid named "density", else the
/// first float grid. Throws scanvdb::Error naming the file and the grids it does hold.
openvdb::FloatGrid::Ptr findFloatGrid(const openvdb::GridPtrVec& grids, const std::string& name,
                                      const std::filesystem::path& path);

} // namespace scanvdb::store
