#pragma once

/// @file TestSupport.h
/// @brief Small helpers shared by the tests: scratch directories and the CLI under test.

#include <filesystem>
#include <string>

namespace scanvdb::test {

/// A fresh directory under the system temp dir, removed when the object goes away.
class ScratchDir {
public:
    explicit ScratchDir(const std::string& tag);
    ~ScratchDir();
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    const std::filesystem::path& path() const { return mPath; }
    std::filesystem::path operator/(const std::string& name) const { return mPath / name; }

private:
    std::filesystem::path mPath;
};

} // namespace scanvdb::test
