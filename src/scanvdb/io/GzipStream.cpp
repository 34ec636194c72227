#include <scanvdb/io/GzipStream.h>

#include <scanvdb/core/Error.h>

#include <zlib.h>

#include <algorithm>
#include <climits>
#include <cstring>
#include <vector>

namespace scanvdb::io {

struct GzipStream::Impl {
    std::FILE* file;
    int64_t start;
    std::string path;
    z_stream z{};
    std::vector<unsigned char> in = std::vector<unsigned char>(std::size_t(1) << 17);
    bool inMember = true; ///< inside a member (false: after a trailer)
    bool end = false;     ///< the data ended: after a trailer, nothing or no member follows
    bool cut = false;     ///< the file ended inside a member
    bool eof = false;     ///< the file has no more bytes

    void damaged(const char* why) const {
        throw Error(path, std::string("gzip data is damaged: ") + (why ? why : "zlib error"));
    }

    /// Makes at least @a least unread bytes available if the file has them; false if not.
    bool fill(std::size_t least) {
        if (z.avail_in >= least)
            return true;
        if (eof)
            return false;
        if (z.avail_in > 0)
            std::memmove(in.data(), z.next_in, z.avail_in);
        std::size_t have = z.avail_in;
        while (have < least && !eof) {
            const std::size_t got = std::fread(in.data() + have, 1, in.size() - have, file);
            if (got == 0) {
                if (std::ferror(file))
                    throw Error(path, "cannot be read (gzip data)");
                eof = true;
            }
            have += got;
        }
        z.next_in = in.data();
        z.avail_in = uInt(have);
        return have >= least;
    }

    /// After a trailer: another member follows (its magic), or the data end there.
    void nextMember() {
        if (fill(2) && z.next_in[0] == 0x1f && z.next_in[1] == 0x8b) {
            if (inflateReset(&z) != Z_OK)
                damaged(z.msg);
            inMember = true;
        } else {
            end = true;
        }
    }
};

GzipStream::GzipStream(std::FILE* file, int64_t start, std::string path)
    : mImpl(std::make_unique<Impl>()) {
    Impl& s = *mImpl;
    s.file = file;
    s.start = start;
    s.path = std::move(path);
    if (inflateInit2(&s.z, 15 + 16) != Z_OK) // gzip members only
        throw Error(s.path, "cannot start decompressing (zlib)");
    rewind();
}

GzipStream::~GzipStream() {
    inflateEnd(&mImpl->z);
}

void GzipStream::rewind() {
    Impl& s = *mImpl;
    if (fseeko(s.file, off_t(s.start), SEEK_SET) != 0)
        throw Error(s.path, "cannot seek to its gzip data");
    if (inflateReset(&s.z) != Z_OK)
        s.damaged(s.z.msg);
    s.z.next_in = s.in.data();
    s.z.avail_in = 0;
    s.inMember = true;
    s.end = s.cut = s.eof = false;
}

std::size_t GzipStream::read(void* out, std::size_t bytes) {
    Impl& s = *mImpl;
    unsigned char* to = static_cast<unsigned char*>(out);
    std::size_t done = 0;
    while (done < bytes && !s.end && !s.cut) {
        if (!s.inMember) {
            s.nextMember();
            continue;
        }
        if (s.z.avail_in == 0 && !s.fill(1)) {
            s.cut = true; // the file ended inside a member
            break;
        }
        s.z.next_out = to + done;
        s.z.avail_out = uInt(std::min<std::size_t>(bytes - done, UINT_MAX));
        const uInt room = s.z.avail_out;
        const int ret = inflate(&s.z, Z_NO_FLUSH);
        done += room - s.z.avail_out;
        if (ret == Z_STREAM_END)
            s.inMember = false; // inflate checked the trailer's CRC-32 and length
        else if (ret != Z_OK && ret != Z_BUF_ERROR)
            s.damaged(s.z.msg);
    }
    return done;
}

uint64_t GzipStream::skip(uint64_t bytes) {
    std::vector<unsigned char> sink(std::size_t(1) << 16);
    uint64_t done = 0;
    while (done < bytes) {
        const std::size_t want = std::size_t(std::min<uint64_t>(bytes - done, sink.size()));
        const std::size_t got = read(sink.data(), want);
        done += got;
        if (got < want)
            break;
    }
    return done;
}

void GzipStream::verifyToEnd() {
    skip(UINT64_MAX);
    if (mImpl->cut)
        mImpl->damaged("unexpected end of file");
}

bool startsGzip(std::FILE* file, int64_t start) {
    unsigned char magic[2] = {};
    return fseeko(file, off_t(start), SEEK_SET) == 0 && std::fread(magic, 1, 2, file) == 2 &&
           magic[0] == 0x1f && magic[1] == 0x8b;
}

} // namespace scanvdb::io
