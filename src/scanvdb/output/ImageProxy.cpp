#include <scanvdb/output/ImageProxy.h>

namespace scanvdb::output {

CheckedProxy::CheckedProxy(core::CheckedFile& file, const std::string& name)
    : IOProxy(name, IOProxy::Write), mFile(file) {}

size_t CheckedProxy::read(void* buf, size_t size) {
    const size_t n = pread(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
}

size_t CheckedProxy::write(const void* buf, size_t size) {
    const size_t n = pwrite(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
}

size_t CheckedProxy::pread(void* buf, size_t size, int64_t offset) {
    try {
        return mFile.pread(buf, size, offset);
    } catch (const std::exception&) {
        return 0;
    }
}

size_t CheckedProxy::pwrite(const void* buf, size_t size, int64_t offset) {
    try {
        mFile.pwrite(buf, size, offset);
        return size;
    } catch (const std::exception& e) {
        error(e.what());
        return 0;
    }
}

size_t CheckedProxy::size() const {
    try {
        return size_t(mFile.size());
    } catch (const std::exception&) {
        return 0;
    }
}

} // namespace scanvdb::output
