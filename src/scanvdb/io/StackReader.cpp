#include <scanvdb/core/FileName.h>
#include <scanvdb/io/StackReader.h>

#include <scanvdb/core/Error.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <optional>
#include <set>

namespace fs = std::filesystem;

namespace scanvdb::io {

bool naturalLess(const std::string& a, const std::string& b) {
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        const bool da = std::isdigit(static_cast<unsigned char>(a[i]));
        const bool db = std::isdigit(static_cast<unsigned char>(b[j]));
        if (da && db) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie])))
                ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je])))
                ++je;
            // Compare digit runs by value: strip leading zeros, then longer is larger.
            std::size_t is = i, js = j;
            while (is + 1 < ie && a[is] == '0')
                ++is;
            while (js + 1 < je && b[js] == '0')
                ++js;
            if (ie - is != je - js)
                return ie - is < je - js;
            const int c = a.compare(is, ie - is, b, js, je - js);
            if (c != 0)
                return c < 0;
            if (ie - i != je - j)
                return ie - i < je - j; // "01" after "1"
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j])
                return a[i] < b[j];
            ++i;
            ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

namespace {

std::set<std::string> imageExtensions() {
    // OIIO's "extension_list" reads "tiff:tif,tiff;jpeg:jpg,jpe,jpeg;...".
    std::set<std::string> exts;
    const std::string list = OIIO::get_string_attribute("extension_list");
    std::size_t pos = 0;
    while (pos < list.size()) {
        std::size_t end = list.find(';', pos);
        if (end == std::string::npos)
            end = list.size();
        const std::string entry = list.substr(pos, end - pos);
        const std::size_t colon = entry.find(':');
        std::string names = colon == std::string::npos ? entry : entry.substr(colon + 1);
        std::size_t p = 0;
        while (p <= names.size()) {
            std::size_t comma = names.find(',', p);
            if (comma == std::string::npos)
                comma = names.size();
            if (comma > p)
                exts.insert("." + names.substr(p, comma - p));
            p = comma + 1;
        }
        pos = end + 1;
    }
    return exts;
}

/// A file name split around its last run of digits: "s_0042.png" -> ("s_", 42, 4, ".png").
struct Numbered {
    std::string prefix, suffix;
    long long number = 0;
    std::size_t digits = 0;
};

std::optional<Numbered> splitNumber(const std::string& name) {
    const std::size_t end = name.find_last_of("0123456789");
    if (end == std::string::npos)
        return std::nullopt;
    std::size_t begin = end;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1])))
        --begin;
    if (end + 1 - begin > 15)
        return std::nullopt;
    Numbered n;
    n.prefix = name.substr(0, begin);
    n.suffix = name.substr(end + 1);
    n.digits = end + 1 - begin;
    n.number = std::stoll(name.substr(begin, n.digits));
    return n;
}

/// Throws naming the first missing file when @a files (sorted) are numbered at a regular step
/// with one name pattern, except where the numbering jumps: a slice missing from the middle
/// of a stack would otherwise shift every slice above it down by one.
void requireNoGap(const std::vector<std::string>& files) {
    if (files.size() < 3)
        return;
    std::vector<Numbered> numbers;
    for (const std::string& f : files) {
        std::optional<Numbered> n = splitNumber(fs::path(f).filename().string());
        if (!n || (!numbers.empty() &&
                   (n->prefix != numbers[0].prefix || n->suffix != numbers[0].suffix)))
            return; // no one numbering: nothing to check
        numbers.push_back(*n);
    }
    // The numbering's step is its smallest; a jump by a multiple of it is a hole.
    long long step = 0;
    for (std::size_t k = 0; k + 1 < numbers.size(); ++k) {
        const long long d = numbers[k + 1].number - numbers[k].number;
        if (d <= 0)
            return; // numbers repeat (s1, s01): no one numbering
        step = step == 0 ? d : std::min(step, d);
    }
    for (std::size_t k = 0; k + 1 < numbers.size(); ++k) {
        const long long d = numbers[k + 1].number - numbers[k].number;
        if (d % step != 0)
            return; // an irregular numbering, not a hole
    }
    for (std::size_t k = 0; k + 1 < numbers.size(); ++k) {
        if (numbers[k + 1].number - numbers[k].number == step)
            continue;
        std::string missing = std::to_string(numbers[k].number + step);
        if (missing.size() < numbers[k].digits)
            missing.insert(0, numbers[k].digits - missing.size(), '0');
        const fs::path dir = fs::path(files[k]).parent_path();
        throw Error((dir / (numbers[k].prefix + missing + numbers[k].suffix)).string(),
                    "missing from the stack: slice " + std::to_string(k) + " is " +
                        fs::path(files[k]).filename().string() + ", the next file is " +
                        fs::path(files[k + 1]).filename().string());
    }
}

} // namespace

std::vector<std::string> listStackFiles(const std::vector<std::string>& inputs) {
    std::vector<std::string> files;
    if (inputs.size() == 1 && fs::is_directory(inputs[0])) {
        const std::set<std::string> exts = imageExtensions();
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(inputs[0], ec)) {
            const std::string name = entry.path().filename().string();
            if (name.empty() || name[0] == '.' || !entry.is_regular_file())
                continue;
            if (exts.count(core::lowercase(entry.path().extension().string())))
                files.push_back(entry.path().string());
        }
        if (ec)
            throw Error(inputs[0], "cannot list directory: " + ec.message());
        if (files.empty())
            throw Error(inputs[0], "directory holds no image files");
    } else {
        files = inputs;
        // The same slice twice (a glob given twice, a name and a link to it) would stack
        // a copy of it as another slice, and every slice above it one place too high.
        for (std::size_t i = 0; i < files.size(); ++i)
            for (std::size_t j = 0; j < i; ++j) {
                std::error_code ec;
                if (fs::equivalent(files[i], files[j], ec))
                    throw Error(files[i], "is named twice as a slice (also as " + files[j] +
                                              "); every slice is one file");
            }
    }
    std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
        return naturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
    });
    if (files.empty())
        throw Error("", "no input slices given");
    return files;
}

StackReader::StackReader(const std::vector<std::string>& files, ChannelChoice channel)
    : mFiles(files), mChannel(channel) {
    if (mFiles.empty())
        throw Error("", "no input slices given");
    requireNoGap(mFiles);
    mPath = fs::path(mFiles[0]).parent_path().string();
    if (mPath.empty())
        mPath = ".";
    ImageFile first(mFiles[0], channel);
    mInfo.nx = first.width();
    mInfo.ny = first.height();
    mInfo.nz = int(mFiles.size());
    mInfo.type = first.type();
    mInfo.channels = channelCount(channel);
    mInfo.format = "stack";
    mInfo.description = std::to_string(mFiles.size()) + " slice files";
    for (std::size_t k = 1; k < mFiles.size(); ++k) {
        ImageFile slice(mFiles[k], channel);
        if (slice.width() != mInfo.nx || slice.height() != mInfo.ny)
            throw Error(mFiles[k],
                        "slice " + std::to_string(k) + " is " + std::to_string(slice.width()) +
                            "x" + std::to_string(slice.height()) + ", but slice 0 (" + mFiles[0] +
                            ") is " + std::to_string(mInfo.nx) + "x" + std::to_string(mInfo.ny));
        if (slice.type() != mInfo.type)
            throw Error(mFiles[k], std::string("slice ") + std::to_string(k) + " holds " +
                                       kSampleTypeNames.name(slice.type()) +
                                       " samples, but slice 0 holds " +
                                       kSampleTypeNames.name(mInfo.type));
    }
}

namespace {

/// Slices [k0, k0 + count) of @a files decoded into @a out as StackReader::readSlices() lays
/// them out, each image's rows reversed so that j = 0 is the bottom.
template <typename Sample>
void readStackSlices(const std::vector<std::string>& files, ChannelChoice channel,
                     const VolumeInfo& info, int k0, int count, Sample* out) {
    const int nx = info.nx, ny = info.ny;
    const std::size_t plane = info.sliceVoxels();
    for (int k = k0; k < k0 + count; ++k) {
        ImageFile image(files.at(std::size_t(k)), channel);
        Sample* slice = out + std::size_t(k - k0) * std::size_t(info.channels) * plane;
        image.readRows(0, ny, slice);
        for (int c = 0; c < info.channels; ++c) {
            Sample* p = slice + std::size_t(c) * plane;
            for (int a = 0, b = ny - 1; a < b; ++a, --b)
                std::swap_ranges(p + std::size_t(a) * nx, p + std::size_t(a + 1) * nx,
                                 p + std::size_t(b) * nx);
        }
    }
}

} // namespace

void StackReader::readSlices(int k0, int count, float* out) {
    readStackSlices(mFiles, mChannel, mInfo, k0, count, out);
}

void StackReader::readByteSlices(int k0, int count, std::uint8_t* out) {
    readStackSlices(mFiles, mChannel, mInfo, k0, count, out);
}

} // namespace scanvdb::io
