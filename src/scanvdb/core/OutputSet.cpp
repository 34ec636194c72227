#include <scanvdb/core/OutputSet.h>

#include <scanvdb/core/Error.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

// AddressSanitizer's build: GCC defines __SANITIZE_ADDRESS__, clang has the feature test.
#if defined(__SANITIZE_ADDRESS__)
#define SCANVDB_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SCANVDB_ADDRESS_SANITIZER 1
#endif
#endif
#ifndef SCANVDB_ADDRESS_SANITIZER
#define SCANVDB_ADDRESS_SANITIZER 0
#endif

namespace scanvdb::core {

namespace {

const char* const kSuffix = ".scanvdb-tmp";

// ---------------------------------------------------------------------------------------------
// Temporaries a signal handler may remove. Nodes are pushed onto a lock-free list and never
// freed, so the handler (which may not allocate or lock) can walk it at any moment.

struct TempNode {
    std::atomic<bool> live{true};
    TempNode* next = nullptr;
    std::string path;
};
std::atomic<TempNode*> gTemps{nullptr};
std::atomic<int> gCommitting{0};
std::atomic<int> gPendingSignal{0};

TempNode* registerTemp(const fs::path& path) {
    auto* node = new TempNode; // intentionally never freed (see above)
    node->path = path.string();
    node->next = gTemps.load();
    while (!gTemps.compare_exchange_weak(node->next, node)) {
    }
    return node;
}

void removeLiveTemps() {
    for (TempNode* n = gTemps.load(); n; n = n->next)
        if (n->live.load())
            ::unlink(n->path.c_str()); // async-signal-safe
}

void endBySignal(int sig) {
    removeLiveTemps();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

extern "C" void onCrashSignal(int sig) {
    endBySignal(sig);
}

extern "C" void onTerminatingSignal(int sig) {
    // Mid-commit, a temporary may hold a replaced target's old bytes: finish the commit
    // (or its rollback) first; commit() raises the signal again when it is done.
    if (gCommitting.load() > 0) {
        gPendingSignal.store(sig);
        return;
    }
    endBySignal(sig);
}

/// Each pending output's node; guarded by nodesMutex().
std::map<const PendingOutput*, TempNode*>& nodes() {
    static std::map<const PendingOutput*, TempNode*> map;
    return map;
}
std::mutex& nodesMutex() {
    static std::mutex m;
    return m;
}
void retire(const PendingOutput* o) {
    std::lock_guard<std::mutex> lock(nodesMutex());
    auto it = nodes().find(o);
    if (it == nodes().end())
        return;
    it->second->live.store(false);
    nodes().erase(it);
}

[[noreturn]] void throwErrno(const fs::path& target, const std::string& what) {
    throw Error(target.string(), what + ": " + std::strerror(errno));
}

bool isAlive(long pid) {
    return ::kill(pid_t(pid), 0) == 0 || errno == EPERM;
}

/// The target file name and PID of a temporary named ".NAME.PID.N.scanvdb-tmp"; PID -1 when
/// @a name is no such temporary.
std::pair<std::string, long> temporaryOwner(const std::string& name) {
    const std::size_t suffix = std::strlen(kSuffix);
    if (name.size() <= suffix + 1 || name[0] != '.' ||
        name.compare(name.size() - suffix, suffix, kSuffix) != 0)
        return {{}, -1};
    const std::string stem = name.substr(1, name.size() - 1 - suffix); // NAME.PID.N
    auto digits = [](const std::string& t) {
        return !t.empty() && t.size() <= 9 &&
               t.find_first_not_of("0123456789") == std::string::npos;
    };
    const std::size_t d2 = stem.rfind('.');
    if (d2 == std::string::npos || d2 == 0 || !digits(stem.substr(d2 + 1)))
        return {{}, -1};
    const std::size_t d1 = stem.rfind('.', d2 - 1);
    if (d1 == std::string::npos || d1 == 0 || !digits(stem.substr(d1 + 1, d2 - d1 - 1)))
        return {{}, -1};
    return {stem.substr(0, d1), std::stol(stem.substr(d1 + 1, d2 - d1 - 1))};
}

std::string normalised(const fs::path& target) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(target, ec), ec);
    if (ec)
        p = fs::absolute(target, ec).lexically_normal();
    return p.string();
}

int renameNoReplace(const fs::path& from, const fs::path& to) {
    if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0)
        return 0;
    if (errno != EINVAL && errno != ENOSYS)
        return -1;
    // File systems without RENAME_NOREPLACE: link() fails atomically if the name exists.
    if (::link(from.c_str(), to.c_str()) != 0)
        return -1;
    ::unlink(from.c_str());
    return 0;
}

void fsyncDirectory(const fs::path& dir) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return;
    ::fsync(fd); // best effort: the files themselves are already on disk
    ::close(fd);
}

fs::path directoryOf(const fs::path& target) {
    const fs::path dir = target.parent_path();
    return dir.empty() ? fs::path(".") : dir;
}

} // namespace

void removeAllTemporaries() {
    removeLiveTemps();
}

fs::path temporaryName(const fs::path& target, long pid, unsigned n) {
    return directoryOf(target) / ("." + target.filename().string() + "." + std::to_string(pid) +
                                  "." + std::to_string(n) + kSuffix);
}

void OutputSet::removeStaleTemporaries(const fs::path& target) {
    // Each directory is listed once per set: a sequence of many frames adds many targets.
    const std::string dir = normalised(directoryOf(target));
    if (mScannedDirs.insert(dir).second) {
        std::error_code ec;
        for (fs::directory_iterator it(directoryOf(target), ec), end; !ec && it != end;
             it.increment(ec)) {
            const auto [name, pid] = temporaryOwner(it->path().filename().string());
            if (pid <= 0 || pid == long(::getpid()) || isAlive(pid))
                continue;
            struct stat st;
            if (::lstat(it->path().c_str(), &st) == 0 && S_ISREG(st.st_mode))
                mStale[dir + "/" + name].push_back(it->path());
        }
    }
    auto it = mStale.find(dir + "/" + target.filename().string());
    if (it == mStale.end())
        return;
    for (const auto& path : it->second)
        ::unlink(path.c_str());
    mStale.erase(it);
}

CheckedFile& PendingOutput::open() {
    mFile.reset();
    mFinished = false;
    mFile = std::make_unique<CheckedFile>(mTemp, mTarget.string());
    return *mFile;
}

void PendingOutput::finish() {
    if (!mFile)
        throw Error(mTarget.string(), "nothing was written");
    mFile->finish();
    mFile.reset();
    mFinished = true;
}

OutputSet::OutputSet(bool overwrite) : mOverwrite(overwrite) {}

OutputSet::~OutputSet() {
    for (auto& o : mOutputs) {
        o->mFile.reset();
        retire(o.get());
        if (!mCommitted)
            ::unlink(o->mTemp.c_str());
    }
}

void OutputSet::protectInput(const fs::path& input) {
    struct stat st;
    if (::stat(input.c_str(), &st) == 0 && S_ISREG(st.st_mode))
        mInputs.emplace_back(std::uint64_t(st.st_dev), std::uint64_t(st.st_ino));
}

PendingOutput& OutputSet::add(const fs::path& target) {
    const std::string name = target.string();
    if (target.empty())
        throw Error("", "no output file given");
    if (target.filename().empty() || target.filename() == "." || target.filename() == "..")
        throw Error(name, "names a directory, not an output file");
    struct stat st;
    const bool exists = ::lstat(target.c_str(), &st) == 0;
    if (exists) {
        if (S_ISLNK(st.st_mode))
            throw Error(name, "is a symbolic link; outputs never follow or replace links "
                              "(give the path of the file itself)");
        if (S_ISDIR(st.st_mode))
            throw Error(name, "is a directory, not an output file");
        if (!S_ISREG(st.st_mode))
            throw Error(name, "exists and is not a regular file (a device, FIFO or socket); "
                              "it is never replaced, whether overwriting is allowed or not");
        for (const auto& [dev, ino] : mInputs)
            if (std::uint64_t(st.st_dev) == dev && std::uint64_t(st.st_ino) == ino)
                throw Error(name, "is also an input of this run; an output never replaces an "
                                  "input, whether overwriting is allowed or not");
        if (!mOverwrite)
            throw OutputExistsError(name);
    }
    const fs::path dir = directoryOf(target);
    struct stat ds;
    if (::stat(dir.c_str(), &ds) != 0 || !S_ISDIR(ds.st_mode))
        throw Error(name, "output directory does not exist");
    if (::access(dir.c_str(), W_OK) != 0)
        throwErrno(target, "output directory is not writable");

    auto out = std::unique_ptr<PendingOutput>(new PendingOutput);
    out->mTarget = target;
    out->mKey = normalised(target);
    for (const auto& other : mOutputs) {
        struct stat os;
        const bool same =
            other->mKey == out->mKey || (exists && ::stat(other->mTarget.c_str(), &os) == 0 &&
                                         os.st_dev == st.st_dev && os.st_ino == st.st_ino);
        if (same)
            throw Error(name, "is named twice as an output (also as " + other->mTarget.string() +
                                  "): every output needs a file of its own");
    }

    removeStaleTemporaries(target);
    static std::atomic<unsigned> counter{0};
    for (;;) {
        out->mTemp = temporaryName(target, long(::getpid()), counter++);
        const int fd =
            ::open(out->mTemp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
        if (fd >= 0) {
            ::close(fd);
            break;
        }
        if (errno != EEXIST)
            throwErrno(target, "cannot create a file in the output directory");
    }
    {
        std::lock_guard<std::mutex> lock(nodesMutex());
        nodes()[out.get()] = registerTemp(out->mTemp);
    }
    mOutputs.push_back(std::move(out));
    return *mOutputs.back();
}

void OutputSet::rollback(std::size_t placed) {
    for (std::size_t i = placed; i-- > 0;) {
        PendingOutput& o = *mOutputs[i];
        if (o.mExchanged) {
            // The old target is at the temporary: swap it back, then drop the new bytes.
            ::renameat2(AT_FDCWD, o.mTemp.c_str(), AT_FDCWD, o.mTarget.c_str(), RENAME_EXCHANGE);
        } else if (o.mPlaced) {
            ::unlink(o.mTarget.c_str());
        }
        o.mExchanged = o.mPlaced = false;
    }
}

void OutputSet::commit() {
    if (mCommitted)
        throw Error("", "outputs were already committed");
    for (const auto& o : mOutputs)
        if (!o->mFinished)
            throw Error(o->mTarget.string(), "was not written");

    ++gCommitting;
    std::size_t i = 0;
    try {
        for (; i < mOutputs.size(); ++i) {
            PendingOutput& o = *mOutputs[i];
            const char* target = o.mTarget.c_str();
            struct stat st;
            const bool exists = ::lstat(target, &st) == 0;
            if (exists && !S_ISREG(st.st_mode))
                throw Error(o.mTarget.string(), "was replaced meanwhile by something that is not "
                                                "a regular file; it is not overwritten");
            if (mOverwrite && exists) {
                if (::renameat2(AT_FDCWD, o.mTemp.c_str(), AT_FDCWD, target, RENAME_EXCHANGE) ==
                    0) {
                    o.mExchanged = o.mPlaced = true;
                    continue;
                }
                if (errno == EINVAL || errno == ENOSYS) {
                    // No exchange on this file system: a plain rename, which cannot be undone.
                    if (::rename(o.mTemp.c_str(), target) != 0)
                        throwErrno(o.mTarget, "cannot move output into place");
                    o.mPlaced = true;
                    continue;
                }
                if (errno != ENOENT)
                    throwErrno(o.mTarget, "cannot move output into place");
            }
            if (renameNoReplace(o.mTemp, o.mTarget) != 0) {
                if (errno == EEXIST && !mOverwrite)
                    throw Error(o.mTarget.string(), "appeared while this run was writing it "
                                                    "(another run?); it was left as it is");
                throwErrno(o.mTarget, "cannot move output into place");
            }
            o.mPlaced = true;
        }
    } catch (...) {
        rollback(i);
        --gCommitting;
        if (const int sig = gPendingSignal.exchange(0))
            endBySignal(sig);
        throw;
    }
    std::set<std::string> dirs;
    for (auto& o : mOutputs) {
        if (o->mExchanged)
            ::unlink(o->mTemp.c_str()); // the replaced target's old bytes
        dirs.insert(directoryOf(o->mTarget).string());
    }
    for (const auto& d : dirs)
        fsyncDirectory(d);
    mCommitted = true;
    for (auto& o : mOutputs)
        retire(o.get());
    --gCommitting;
    if (const int sig = gPendingSignal.exchange(0))
        endBySignal(sig);
}

void installSignalCleanup() {
    static std::once_flag once;
    std::call_once(once, [] {
        struct sigaction sa;
        std::memset(&sa, 0, sizeof(sa));
        sa.sa_handler = onTerminatingSignal;
        sigemptyset(&sa.sa_mask);
        for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
            struct sigaction old;
            // Keep a signal that the parent chose to ignore (nohup) ignored.
            if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN)
                continue;
            ::sigaction(sig, &sa, nullptr);
        }
        std::signal(SIGXFSZ, SIG_IGN);
#if !SCANVDB_ADDRESS_SANITIZER
        // A crash (a bug here or in a library) still leaves no temporary: remove them, then
        // end by the same signal, so the exit status and any core dump stay the crash's.
        // AddressSanitizer's build keeps its own handlers, whose report says where it was.
        struct sigaction crash;
        std::memset(&crash, 0, sizeof(crash));
        crash.sa_handler = onCrashSignal;
        sigemptyset(&crash.sa_mask);
        crash.sa_flags = SA_RESETHAND;
        for (int sig : {SIGSEGV, SIGABRT, SIGFPE, SIGILL})
            ::sigaction(sig, &crash, nullptr);
#endif
    });
}

void requireReadable(const fs::path& path, bool allowDirectory) {
    const std::string name = path.string();
    std::error_code ec;
    if (!fs::exists(path, ec))
        throw Error(name, "no such file");
    if (fs::is_directory(path, ec)) {
        if (allowDirectory)
            return;
        throw Error(name, "is a directory, expected a file");
    }
    // A FIFO or a device would block the open below, or stream without end: only files.
    if (!fs::is_regular_file(path, ec))
        throw Error(name, "is not a regular file (a device, FIFO or socket?)");
    std::ifstream probe(path, std::ios::binary);
    if (!probe)
        throw Error(name, "cannot be opened for reading: " + std::string(std::strerror(errno)));
}

} // namespace scanvdb::core
