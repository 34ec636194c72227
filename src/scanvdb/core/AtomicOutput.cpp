#include <scanvdb/core/AtomicOutput.h>

#include <scanvdb/core/Error.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace scanvdb::core {

AtomicOutput::AtomicOutput(const fs::path& target, bool overwrite) : mTarget(target)
{
    const std::string name = target.string();
    if (target.empty()) throw Error("", "no output file given");
    std::error_code ec;
    if (fs::is_directory(target, ec)) throw Error(name, "is a directory, not an output file");
    if (fs::exists(target, ec) && !overwrite)
        throw OutputExistsError(name);
    fs::path dir = target.parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec)) throw Error(name, "output directory does not exist");
    if (::access(dir.c_str(), W_OK) != 0)
        throw Error(name, "output directory is not writable: " + std::string(std::strerror(errno)));

    static std::atomic<unsigned> counter{0};
    mTemp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                   std::to_string(counter++) + target.extension().string());
}

AtomicOutput::~AtomicOutput()
{
    if (!mCommitted) {
        std::error_code ec;
        fs::remove(mTemp, ec);
    }
}

void AtomicOutput::commit()
{
    std::error_code ec;
    if (!fs::exists(mTemp, ec)) throw Error(mTarget.string(), "nothing was written");
    fs::rename(mTemp, mTarget, ec);
    if (ec) throw Error(mTarget.string(), "cannot move output into place: " + ec.message());
    mCommitted = true;
}

void requireReadable(const fs::path& path, bool allowDirectory)
{
    const std::string name = path.string();
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(name, "no such file");
    if (fs::is_directory(path, ec)) {
        if (allowDirectory) return;
        throw Error(name, "is a directory, expected a file");
    }
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw Error(name, "cannot be opened for reading: " + std::string(std::strerror(errno)));
}

} // namespace scanvdb::core
