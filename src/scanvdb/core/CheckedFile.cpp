#include <scanvdb/core/CheckedFile.h>

#include <scanvdb/core/Error.h>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <streambuf>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace scanvdb::core {

/// The stream()'s buffer: bytes collect here and leave through CheckedFile::write().
class CheckedFile::Buffer : public std::streambuf {
public:
    explicit Buffer(CheckedFile& file) : mFile(file), mData(1 << 18) {
        setp(mData.data(), mData.data() + mData.size());
    }
    void drain() {
        const std::ptrdiff_t n = pptr() - pbase();
        setp(mData.data(), mData.data() + mData.size());
        if (n > 0)
            mFile.write(mData.data(), std::size_t(n));
    }

protected:
    int_type overflow(int_type c) override {
        drain();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char* s, std::streamsize n) override {
        if (n >= std::streamsize(mData.size()) / 2) {
            drain();
            mFile.write(s, std::size_t(n));
            return n;
        }
        return std::streambuf::xsputn(s, n);
    }
    int sync() override {
        drain();
        return 0;
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
        drain();
        std::int64_t target = off;
        if (dir == std::ios_base::cur)
            target += mFile.tell();
        else if (dir == std::ios_base::end)
            target += mFile.size();
        if (!(dir == std::ios_base::cur && off == 0))
            mFile.seek(target);
        return pos_type(off_type(target));
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode) override {
        drain();
        mFile.seek(std::int64_t(pos));
        return pos;
    }

private:
    CheckedFile& mFile;
    std::vector<char> mData;
};

CheckedFile::CheckedFile(const std::filesystem::path& path, const std::string& name) : mName(name) {
    // O_NOFOLLOW: the temporary is ours; a symlink planted in its place is not followed.
    mFd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0666);
    if (mFd < 0)
        throw Error(mName, std::string("cannot open for writing: ") + std::strerror(errno));
}

CheckedFile::~CheckedFile() {
    if (mFd >= 0)
        ::close(mFd);
}

void CheckedFile::raise(const std::string& what) {
    if (mError.empty())
        mError = what;
    throw Error(mName, mError);
}

void CheckedFile::fail(const std::string& what) {
    if (mError.empty())
        mError = what;
}

void CheckedFile::write(const void* data, std::size_t size) {
    if (!mError.empty())
        raise(mError);
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(mFd, p, size);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            raise(std::string("write failed: ") + std::strerror(n < 0 ? errno : EIO));
        p += n;
        size -= std::size_t(n);
    }
}

void CheckedFile::pwrite(const void* data, std::size_t size, std::int64_t offset) {
    if (!mError.empty())
        raise(mError);
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::pwrite(mFd, p, size, off_t(offset));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            raise(std::string("write failed: ") + std::strerror(n < 0 ? errno : EIO));
        p += n;
        offset += n;
        size -= std::size_t(n);
    }
}

std::size_t CheckedFile::pread(void* data, std::size_t size, std::int64_t offset) {
    if (mStream)
        mStream->flush();
    ssize_t n;
    do {
        n = ::pread(mFd, data, size, off_t(offset));
    } while (n < 0 && errno == EINTR);
    if (n < 0)
        raise(std::string("read-back failed: ") + std::strerror(errno));
    return std::size_t(n);
}

void CheckedFile::seek(std::int64_t offset) {
    if (::lseek(mFd, off_t(offset), SEEK_SET) < 0)
        raise(std::string("seek failed: ") + std::strerror(errno));
}

std::int64_t CheckedFile::tell() {
    const off_t pos = ::lseek(mFd, 0, SEEK_CUR);
    if (pos < 0)
        raise(std::string("seek failed: ") + std::strerror(errno));
    return std::int64_t(pos);
}

std::int64_t CheckedFile::size() {
    struct stat st;
    if (::fstat(mFd, &st) != 0)
        raise(std::string("stat failed: ") + std::strerror(errno));
    return std::int64_t(st.st_size);
}

std::ostream& CheckedFile::stream() {
    if (!mStream) {
        mBuffer = std::make_unique<Buffer>(*this);
        mStream = std::make_unique<std::ostream>(mBuffer.get());
        mStream->exceptions(std::ios_base::badbit);
    }
    return *mStream;
}

void CheckedFile::finish() {
    if (mFd < 0) {
        if (!mError.empty())
            throw Error(mName, mError);
        return;
    }
    if (mBuffer && mError.empty())
        mBuffer->drain();
    // A delayed-allocation file system may report a full disk only here.
    if (mError.empty() && ::fsync(mFd) != 0)
        mError = std::string("cannot flush to disk: ") + std::strerror(errno);
    const int fd = mFd;
    mFd = -1;
    if (::close(fd) != 0 && mError.empty())
        mError = std::string("cannot close: ") + std::strerror(errno);
    if (!mError.empty())
        throw Error(mName, mError);
}

} // namespace scanvdb::core
