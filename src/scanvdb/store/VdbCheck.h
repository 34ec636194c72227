#pragma once

/// @file VdbCheck.h
/// @brief Checks the bytes of a .vdb file before OpenVDB reads them, and the checksum that
/// scanvdb writes into its own files.
///
/// OpenVDB's reader trusts every count, size and offset in a file: a flipped bit makes it
/// allocate gigabytes, loop, or write past a buffer (a Blosc block's declared size is used
/// before it is compared with the buffer). checkVdbBytes() walks the whole file as OpenVDB will
/// read it (header, file metadata, grid table, each grid's metadata, transform, node topology
/// and every compressed block) and throws on the first thing OpenVDB would misread, so that
/// OpenVDB only ever sees a file whose structure is consistent and whose memory use is bounded
/// by the file's size. Voxel values themselves cannot be checked this way; files scanvdb writes
/// carry a CRC-32 of their bytes for that (see docs/FUZZING.md, "Checksums").

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace scanvdb::store {

/// How much of a file the check reads.
enum class VdbCheckDepth {
    /// Every byte that an eager read hands to OpenVDB, and scanvdb's checksum: what a read
    /// that decodes every leaf needs.
    Everything,
    /// All but the leaf buffers and the checksum: the header, metadata, grid table, transforms,
    /// the whole node topology, the delayed-load tables and, from them, the extent of every leaf
    /// buffer, as OpenVDB's delayed-load read seeks over them. The bytes read are those of the
    /// topology, a small part of a large file; what it accepts, a delayed-load read opens
    /// safely, but decoding a leaf buffer is not covered (readVdbTopology() decodes none).
    Structure
};

/// What one grid's topology holds, counted from its node masks as the walk passes them: what
/// OpenVDB's activeVoxelCount(), leafCount() and evalActiveVoxelBoundingBox() give once the
/// tree is read, without building it.
struct VdbGridCounts {
    std::string storedName; ///< as the grid table holds it (a repeated name has a suffix)
    std::uint64_t leaves = 0;
    std::uint64_t activeVoxels = 0;  ///< in leaves and in active tiles
    bool empty = true;               ///< no active voxel and no active tile
    std::array<int, 3> min{}, max{}; ///< inclusive box of the active voxels and tiles

    /// Widens the box to hold [@a lo, @a hi].
    void include(const std::array<int, 3>& lo, const std::array<int, 3>& hi) {
        for (int a = 0; a < 3; ++a) {
            min[a] = empty ? lo[a] : (lo[a] < min[a] ? lo[a] : min[a]);
            max[a] = empty ? hi[a] : (hi[a] > max[a] ? hi[a] : max[a]);
        }
        empty = false;
    }
};

/// What the walk learnt about a file it accepted.
struct VdbCheckSummary {
    std::size_t grids = 0;
    std::uint64_t leaves = 0;
    /// Bytes of tree nodes OpenVDB will allocate to read every grid (an upper estimate).
    std::uint64_t treeBytes = 0;
    /// The file carries scanvdb's checksum for this very file (its UUID matches).
    bool checksummed = false;
    /// The file's UUID, and the byte offset and length of the value of its checksum metadata
    /// (0 when it has none).
    std::string uuid;
    std::size_t checksumOffset = 0, checksumLength = 0;
    /// Grids whose leaf buffers were stepped over unread (VdbCheckDepth::Structure).
    std::size_t gridsSeeked = 0;
    /// Per grid, in file order; an instance grid has its parent's counts.
    std::vector<VdbGridCounts> gridCounts;
};

/// Told, as a pass over a file's bytes moves on, a range [from, to) it is done with: a caller
/// that maps the file can let go of those pages (core::MappedFile::release) so that a pass over
/// a large file does not keep all of it resident. A pass may still read there (the walk reads
/// a grid's table before the grid); that only faults the page back in.
/// @warning The checksum sums its steps in parallel: it may call it from several threads at
/// once, in any order.
using ReadBehind = std::function<void(std::size_t from, std::size_t to)>;
/// How far a pass moves on between calls of its ReadBehind, and how much it keeps behind.
/// Small, since the pages of the steps in flight count in the resident set beside whatever
/// the process holds (a convert checks its output while the grids it wrote are still in
/// memory); large enough that the calls cost nothing beside reading the step.
constexpr std::size_t kReadBehindStep = std::size_t(8) << 20;

/// Checks a whole .vdb file held in memory. Throws scanvdb::Error(@a name, ...) on a file
/// OpenVDB would misread: not a VDB file, a format this check does not know, a truncated or
/// corrupt structure, a checksum that does not match, or a tree that would take more memory
/// than the file's size can justify.
/// @warning Reentrant: holds no state between calls.
/// With VdbCheckDepth::Structure, the checksum is not verified (checksummed stays false) and
/// the leaf buffers of grids that carry delayed-load tables are not read.
/// @a readBehind, when given, is told of the bytes the walk and the checksum have passed.
VdbCheckSummary checkVdbBytes(const unsigned char* data, std::size_t size, const std::string& name,
                              VdbCheckDepth depth = VdbCheckDepth::Everything,
                              const ReadBehind& readBehind = {});

/// Maps @a path read-only and runs checkVdbBytes() on it, releasing the pages it has passed,
/// so that its resident memory stays a few steps of kReadBehindStep, whatever the file's size.
VdbCheckSummary checkVdbFile(const std::filesystem::path& path,
                             VdbCheckDepth depth = VdbCheckDepth::Everything);

} // namespace scanvdb::store
