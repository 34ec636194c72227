#pragma once

/// @file NanoVdbWriter.h
/// @brief `convert --nanovdb`: float grids as a NanoVDB file (.nvdb), the GPU-friendly,
/// pointer-free form that NanoVDB renderers and `nanovdb_validate` read.
///
/// The NanoVDB conversion is slow to compile (about 40 s), so it lives alone in
/// NanoVdbWriter.cpp and this header names no NanoVDB type.

#include <openvdb/openvdb.h>

#include <filesystem>
#include <vector>

namespace scanvdb::core {
class PendingOutput;
}

namespace scanvdb::store {

/// Writes each of @a grids into @a out (see core::OutputSet). Throws scanvdb::Error naming
/// the target on failure.
void writeNanoVdb(core::PendingOutput& out, const std::vector<openvdb::FloatGrid::ConstPtr>& grids);

/// Writes each of @a grids (names, classes and transforms kept; full statistics and checksums
/// computed) to @a path, uncompressed, through a temporary file. Throws scanvdb::Error naming
/// the file on failure.
void writeNanoVdb(const std::filesystem::path& path,
                  const std::vector<openvdb::FloatGrid::ConstPtr>& grids, bool overwrite);

} // namespace scanvdb::store
