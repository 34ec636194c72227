#pragma once

/// @file AtomicOutput.h
/// @brief Outputs are written to a temporary file beside the target and renamed into place.
///
/// Nothing is lost on failure: an existing output survives unless the caller allowed
/// overwriting, and a failed write leaves no partial file behind. The temporary file lives in
/// the target's directory so that the final rename is atomic on POSIX file systems.

#include <filesystem>
#include <string>

namespace scanvdb::core {

class AtomicOutput {
public:
    /// Checks that @a target may be written: its directory exists and is writable, and the
    /// target itself does not exist unless @a overwrite. Throws scanvdb::Error otherwise.
    AtomicOutput(const std::filesystem::path& target, bool overwrite);
    /// Removes the temporary file unless commit() succeeded.
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    /// Where to write. Its name keeps the target's extension, since writers pick the format
    /// from it (OIIO does).
    const std::filesystem::path& tempPath() const { return mTemp; }
    const std::filesystem::path& target() const { return mTarget; }

    /// Renames the temporary file onto the target. Throws scanvdb::Error on failure.
    void commit();

private:
    std::filesystem::path mTarget;
    std::filesystem::path mTemp;
    bool mCommitted = false;
};

/// Throws scanvdb::Error unless @a path names an existing regular file (or, with
/// @a allowDirectory, a directory) that can be opened for reading.
void requireReadable(const std::filesystem::path& path, bool allowDirectory = false);

} // namespace scanvdb::core
