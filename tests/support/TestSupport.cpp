#include "support/TestSupport.h"

#include <atomic>
#include <random>
#include <unistd.h>

namespace scanvdb::test {

ScratchDir::ScratchDir(const std::string& tag) {
    static std::atomic<int> counter{0};
    mPath = std::filesystem::temp_directory_path() /
            ("scanvdb-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(mPath);
    std::filesystem::create_directories(mPath);
}

ScratchDir::~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(mPath, ec);
}

} // namespace scanvdb::test
