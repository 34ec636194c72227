#pragma once

/// @file ImageProxy.h
/// @brief OIIO writes images through this proxy, so that every byte goes through
/// core::CheckedFile: a write that fails (full disk, file-size limit) is seen even where an
/// image library ignores it (a full disk gave 0-byte PNGs and GIFs and a successful exit).

#include <scanvdb/core/CheckedFile.h>

#include <OpenImageIO/filesystem.h>

#include <string>

namespace scanvdb::output {

/// Failures are remembered by the file (CheckedFile::finish() throws them) and reported to
/// OIIO as short transfers; nothing unwinds through the C image libraries.
class CheckedProxy final : public OIIO::Filesystem::IOProxy {
public:
    CheckedProxy(core::CheckedFile& file, const std::string& name);
    const char* proxytype() const override { return "scanvdb-checked"; }
    void close() override { m_mode = Closed; }
    size_t read(void* buf, size_t size) override;
    size_t write(const void* buf, size_t size) override;
    size_t pread(void* buf, size_t size, int64_t offset) override;
    size_t pwrite(const void* buf, size_t size, int64_t offset) override;
    size_t size() const override;

private:
    core::CheckedFile& mFile;
};

} // namespace scanvdb::output
