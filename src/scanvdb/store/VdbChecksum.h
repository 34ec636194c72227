#pragma once

/// @file VdbChecksum.h
/// @brief The checksum scanvdb writes into its own .vdb files: a CRC-32 of every byte of the
/// file but the checksum's own value, keyed by the file's UUID, stored as file metadata and
/// verified by checkVdbBytes() (VdbCheck.h) before OpenVDB reads the file.

#include <cstddef>
#include <filesystem>
#include <string>

#include <scanvdb/store/VdbCheck.h>

namespace scanvdb::store {

/// Characters of a file UUID, and of the checksum's value "UUID:crc32hex".
inline constexpr std::size_t kUuidChars = 36;
inline constexpr std::size_t kChecksumChars = kUuidChars + 1 + 8;

/// Name of the file-level metadata holding scanvdb's checksum.
extern const char* const kChecksumMetaName;

/// The placeholder value writeVdb() stores under kChecksumMetaName; the file's checksum
/// replaces it, once every other byte is written, with "UUID:CRC" of the file's bytes.
std::string checksumPlaceholder();

/// Where a file's checksum goes and what it is: the value that replaces the placeholder at
/// byte @a offset.
struct VdbChecksumStamp {
    std::size_t offset = 0;
    std::string value;
};

/// The checksum of the complete file at @a path (a temporary output whose bytes are all
/// written; they need not be on disk yet), computed over its placeholder. Throws
/// scanvdb::Error(@a reportName, ...) when the file does not pass checkVdbFile() or has no
/// placeholder. Writing the stamp (and syncing the file once) is the caller's.
VdbChecksumStamp vdbChecksumStamp(const std::filesystem::path& path, const std::string& reportName);

/// The CRC-32 of @a size bytes at @a data but the @a holeLength bytes at @a holeOffset (the
/// checksum's own value), as 8 lower-case hexadecimal digits.
/// @a readBehind, when given, is told of the bytes the sum has passed (see ReadBehind).
std::string crcHex(const unsigned char* data, std::size_t size, std::size_t holeOffset,
                   std::size_t holeLength, const ReadBehind& readBehind = {});

} // namespace scanvdb::store
