#include <scanvdb/store/VdbChecksum.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/MappedFile.h>
#include <scanvdb/store/VdbCheck.h>

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace scanvdb::store {

const char* const kChecksumMetaName = "scanvdb_checksum";

namespace {

std::uint32_t crc32Of(const unsigned char* data, std::size_t size, std::size_t holeOffset,
                      std::size_t holeLength, const ReadBehind& readBehind) {
    uLong crc = crc32(0L, Z_NULL, 0);
    auto add = [&](const unsigned char* p, std::size_t n) {
        while (n > 0) {
            const uInt chunk = uInt(std::min<std::size_t>(n, kReadBehindStep));
            crc = crc32(crc, p, chunk);
            if (readBehind)
                readBehind(std::size_t(p - data), std::size_t(p - data) + chunk);
            p += chunk;
            n -= chunk;
        }
    };
    add(data, holeOffset);
    add(data + holeOffset + holeLength, size - holeOffset - holeLength);
    return std::uint32_t(crc);
}

std::string hex8(std::uint32_t v) {
    static const char digits[] = "0123456789abcdef";
    std::string s(8, '0');
    for (int i = 7; i >= 0; --i, v >>= 4)
        s[std::size_t(i)] = digits[v & 15];
    return s;
}

} // namespace

std::string crcHex(const unsigned char* data, std::size_t size, std::size_t holeOffset,
                   std::size_t holeLength, const ReadBehind& readBehind) {
    return hex8(crc32Of(data, size, holeOffset, holeLength, readBehind));
}

std::string checksumPlaceholder() {
    return std::string(kChecksumChars, '0');
}

VdbChecksumStamp vdbChecksumStamp(const std::filesystem::path& path,
                                  const std::string& reportName) {
    core::MappedFile file(path);
    const ReadBehind release = [&file](std::size_t from, std::size_t to) {
        file.release(from, to);
    };
    VdbCheckSummary summary;
    try {
        summary =
            checkVdbBytes(file.data(), file.size(), reportName, VdbCheckDepth::Everything, release);
    } catch (const Error& e) {
        throw Error(reportName,
                    std::string("wrote a VDB file that fails its own check: ") + e.what());
    }
    const std::string placeholder = checksumPlaceholder();
    if (summary.checksumLength != placeholder.size() ||
        std::memcmp(file.data() + summary.checksumOffset, placeholder.data(), placeholder.size()))
        throw Error(reportName, "the VDB file has no checksum placeholder");
    VdbChecksumStamp stamp;
    stamp.offset = summary.checksumOffset;
    stamp.value =
        summary.uuid + ":" +
        crcHex(file.data(), file.size(), summary.checksumOffset, summary.checksumLength, release);
    return stamp;
}

} // namespace scanvdb::store
