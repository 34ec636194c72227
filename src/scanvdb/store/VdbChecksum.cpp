#include <scanvdb/store/VdbChecksum.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/MappedFile.h>
#include <scanvdb/store/VdbCheck.h>

#include <tbb/parallel_for.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace scanvdb::store {

const char* const kChecksumMetaName = "scanvdb_checksum";

namespace {

std::uint32_t crc32Of(const unsigned char* data, std::size_t size, std::size_t holeOffset,
                      std::size_t holeLength, const ReadBehind& readBehind) {
    // The bytes but the hole, in steps of kReadBehindStep, summed in parallel and combined in
    // order (zlib's crc32_combine), each step told to readBehind once summed.
    struct Step {
        std::size_t from, to;
    };
    std::vector<Step> steps;
    auto split = [&](std::size_t from, std::size_t to) {
        for (std::size_t p = from; p < to; p += kReadBehindStep)
            steps.push_back(Step{p, std::min(to, p + kReadBehindStep)});
    };
    split(0, holeOffset);
    split(holeOffset + holeLength, size);
    std::vector<uLong> sums(steps.size());
    tbb::parallel_for(std::size_t(0), steps.size(), [&](std::size_t i) {
        const Step& s = steps[i];
        sums[i] = crc32(crc32(0L, Z_NULL, 0), data + s.from, uInt(s.to - s.from));
        if (readBehind)
            readBehind(s.from, s.to);
    });
    uLong crc = crc32(0L, Z_NULL, 0);
    for (std::size_t i = 0; i < steps.size(); ++i)
        crc = crc32_combine(crc, sums[i], z_off_t(steps[i].to - steps[i].from));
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
