#pragma once

/// @file OutputSet.h
/// @brief All outputs of one run, claimed before any work and committed together at the end.
///
/// Guarantees (docs/CONVERT.md, "Outputs"):
/// - Every target is checked when it is added, before anything is computed: a name, distinct
///   from every other target of the set (the same file under two names counts as one), in an
///   existing writable directory, and either absent or (only when overwriting is allowed) a
///   regular file. Devices, FIFOs, directories and symbolic links are refused either way: a
///   symlink is never replaced by a file nor followed.
/// - Each output is written to a hidden temporary beside its target,
///   ".NAME.PID.N.scanvdb-tmp", created when the target is added. Its data goes through
///   CheckedFile (every write, flush and close checked) and is fsynced before commit().
/// - commit() moves every temporary into place, or none: without overwriting, each move fails
///   if its target appeared meanwhile (renameat2 RENAME_NOREPLACE, else link() + unlink());
///   when overwriting, an existing target is exchanged (RENAME_EXCHANGE) so that a later
///   failure can put it back. An OutputSet that is destroyed uncommitted removes its
///   temporaries; so do SIGINT, SIGTERM, SIGHUP and crashes once installSignalCleanup() has
///   run.
/// - Temporaries left by a process that died without cleaning up (kill -9, power loss) are
///   removed by the next run that adds the same target, once their PID names no live process.
///
/// @warning Not thread safe: fill, write and commit one set from one thread (different sets
/// may be used from different threads).

#include <scanvdb/core/CheckedFile.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace scanvdb::core {

/// One claimed output: its target and the temporary that receives its bytes.
class PendingOutput {
public:
    const std::filesystem::path& target() const { return mTarget; }
    const std::filesystem::path& tempPath() const { return mTemp; }
    /// The temporary, opened for checked writing (truncating whatever was written before).
    CheckedFile& open();
    /// Flushes, fsyncs and closes the temporary; throws scanvdb::Error naming the target on
    /// any failure. commit() refuses outputs that were not finished.
    void finish();
    bool finished() const { return mFinished; }

private:
    friend class OutputSet;
    std::filesystem::path mTarget, mTemp;
    std::string mKey; ///< normalised path, to tell targets apart
    std::unique_ptr<CheckedFile> mFile;
    bool mFinished = false;
    bool mExchanged = false; ///< commit moved an old target to mTemp
    bool mPlaced = false;    ///< commit moved the new file onto mTarget
};

class OutputSet {
public:
    explicit OutputSet(bool overwrite);
    /// Removes every temporary (and rolls nothing back: an uncommitted set changed no target).
    ~OutputSet();
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;

    /// Claims @a target (see the file comment for the checks). Throws scanvdb::Error naming
    /// the target, or OutputExistsError. The reference stays valid for the set's lifetime.
    PendingOutput& add(const std::filesystem::path& target);
    /// Marks @a input, a file this run reads, as never to be replaced: add() refuses a target
    /// that is the same file (by device and inode: another name or a hard link of it too),
    /// even when overwriting. Call it before add(); a path that is not a file is ignored.
    void protectInput(const std::filesystem::path& input);

    bool overwrite() const { return mOverwrite; }
    std::size_t size() const { return mOutputs.size(); }

    /// Moves every finished temporary onto its target, all or none. Throws scanvdb::Error (or
    /// OutputExistsError when a target appeared meanwhile) after undoing the moves it made.
    void commit();

private:
    void rollback(std::size_t placed);
    /// Removes temporaries of @a target whose PID names no running process.
    void removeStaleTemporaries(const std::filesystem::path& target);
    bool mOverwrite;
    bool mCommitted = false;
    std::vector<std::unique_ptr<PendingOutput>> mOutputs;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> mInputs;     ///< protectInput()'s files
    std::set<std::string> mScannedDirs;                               ///< directories listed
    std::map<std::string, std::vector<std::filesystem::path>> mStale; ///< by "dir/target name"
};

/// Removes the temporaries of every live OutputSet on SIGINT, SIGTERM and SIGHUP, and on a
/// crash (SIGSEGV, SIGABRT, SIGFPE, SIGILL; not in an AddressSanitizer build), then ends the
/// process by the same signal. Also ignores SIGXFSZ, so that a file-size limit
/// (RLIMIT_FSIZE) fails a write with EFBIG instead of killing the process. Idempotent.
void installSignalCleanup();

/// Removes the temporaries of every live OutputSet now (for a process about to end abnormally,
/// e.g. from std::terminate). Async-signal-safe.
void removeAllTemporaries();

/// The temporary name that process @a pid uses for the @a n-th output to @a target.
std::filesystem::path temporaryName(const std::filesystem::path& target, long pid, unsigned n);

/// Throws scanvdb::Error unless @a path names an existing regular file (or, with
/// @a allowDirectory, a directory) that can be opened for reading.
void requireReadable(const std::filesystem::path& path, bool allowDirectory = false);

} // namespace scanvdb::core
