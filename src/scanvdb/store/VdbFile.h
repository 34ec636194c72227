#pragma once

/// @file VdbFile.h
/// @brief Reading and writing .vdb files with clear errors and atomic output.

#include <openvdb/openvdb.h>
#include <scanvdb/core/NameTable.h>

#include <filesystem>
#include <string>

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

/// Reads every grid of a .vdb file. Throws scanvdb::Error naming the file when it is missing,
/// not a VDB file, truncated or corrupt.
openvdb::GridPtrVec readVdb(const std::filesystem::path& path);

/// The float grid named @a name, or when @a name is empty the grid named "density", else the
/// first float grid. Throws scanvdb::Error naming the file and the grids it does hold.
openvdb::FloatGrid::Ptr findFloatGrid(const openvdb::GridPtrVec& grids, const std::string& name,
                                      const std::filesystem::path& path);

} // namespace scanvdb::store
