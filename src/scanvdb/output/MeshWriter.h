#pragma once

/// @file MeshWriter.h
/// @brief Writes an iso-surface mesh as Wavefront OBJ or binary PLY, through core::OutputSet.
///
/// Axes: OBJ is a Y-up format by convention, and importers act on it (Blender's default OBJ
/// import turns file +Y into its +Z and file -Z into its +Y). So a mesh whose world is Z-up
/// (scanvdb's, Blender's) is written to OBJ as (x, z, -y): imported with default settings it
/// lands exactly where it was, on the volume. PLY carries no such convention and Blender 3.4
/// imports it as-is, so PLY is written in world coordinates.

#include <scanvdb/volume/IsoMesh.h>

#include <filesystem>
#include <string>

namespace scanvdb::core {
class PendingOutput;
}

namespace scanvdb::output {

enum class MeshFormat { Obj, Ply };

/// The format from the file name's extension (.obj or .ply, any case); throws scanvdb::Error
/// naming the file otherwise.
MeshFormat meshFormatFromPath(const std::filesystem::path& path);

struct MeshWriteOptions {
    /// Write (x, z, -y) instead of (x, y, z): a Z-up world stored in a Y-up file.
    bool zUpToYUp = false;
    bool overwrite = false;
    /// A comment line at the top of the file (e.g. the creator and iso-value).
    std::string comment;
};

/// The point as written to the file under @a options.
openvdb::Vec3s fileCoordinates(const openvdb::Vec3s& world, const MeshWriteOptions& options);

/// Writes @a mesh into @a out in the format of its target's extension (options.overwrite is
/// the set's business). Throws scanvdb::Error naming the file.
void writeMesh(core::PendingOutput& out, const volume::IsoMesh& mesh,
               const MeshWriteOptions& options);

/// Writes @a mesh in the format of @a path's extension. Throws scanvdb::Error naming the file.
void writeMesh(const std::filesystem::path& path, const volume::IsoMesh& mesh,
               const MeshWriteOptions& options);

} // namespace scanvdb::output
