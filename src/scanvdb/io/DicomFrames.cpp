#include <scanvdb/io/DicomFrames.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/StderrCapture.h>

#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>

namespace scanvdb::io {

namespace {

const gdcm::Tag kPerFrame(0x5200, 0x9230), kShared(0x5200, 0x9229), kPlanePosition(0x0020, 0x9113),
    kPlaneOrientation(0x0020, 0x9116), kPixelMeasures(0x0028, 0x9110),
    kValueTransformation(0x0028, 0x9145), kPosition(0x0020, 0x0032), kOrientation(0x0020, 0x0037),
    kPixelSpacing(0x0028, 0x0030), kThickness(0x0018, 0x0050), kSliceSpacing(0x0018, 0x0088),
    kSlope(0x0028, 0x1053), kIntercept(0x0028, 0x1052), kPixelData(0x7fe0, 0x0010);

std::string trimmed(std::string s) {
    const auto notSpace = [](unsigned char c) { return c != ' ' && c != '\0'; };
    s.erase(std::find_if(s.rbegin(), s.rend(), notSpace).base(), s.end());
    s.erase(s.begin(), std::find_if(s.begin(), s.end(), notSpace));
    return s;
}

/// The items of the sequence @a tag of @a ds (null when absent); the sequences stay alive in
/// @a keep, since GDCM may build them on request.
const gdcm::SequenceOfItems*
sequence(const gdcm::DataSet& ds, const gdcm::Tag& tag,
         std::vector<gdcm::SmartPointer<gdcm::SequenceOfItems>>& keep) {
    if (!ds.FindDataElement(tag))
        return nullptr;
    gdcm::SmartPointer<gdcm::SequenceOfItems> sq = ds.GetDataElement(tag).GetValueAsSQ();
    if (!sq)
        return nullptr;
    keep.push_back(sq);
    return sq.GetPointer();
}

/// The numbers of element @a tag in @a ds; empty when absent or not numbers.
std::vector<double> numbers(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
    if (!ds.FindDataElement(tag))
        return {};
    const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
    if (!bv || !bv->GetPointer())
        return {};
    return parseDicomNumbers(std::string(bv->GetPointer(), bv->GetLength()));
}

/// Looks element @a tag up in the first item of functional group @a group of each data set of
/// @a places in turn (the frame's own item, the shared item), then at the top level @a top.
class GroupLookup {
public:
    GroupLookup(std::vector<const gdcm::DataSet*> places, const gdcm::DataSet& top)
        : mPlaces(std::move(places)), mTop(top) {}

    std::vector<double> get(const gdcm::Tag& group, const gdcm::Tag& tag, std::size_t count) {
        for (const gdcm::DataSet* place : mPlaces) {
            if (!place)
                continue;
            const gdcm::SequenceOfItems* sq = sequence(*place, group, mKeep);
            if (!sq || sq->GetNumberOfItems() < 1)
                continue;
            auto v = numbers(sq->GetItem(1).GetNestedDataSet(), tag);
            if (v.size() == count)
                return v;
        }
        auto v = numbers(mTop, tag);
        return v.size() == count ? v : std::vector<double>{};
    }

private:
    std::vector<const gdcm::DataSet*> mPlaces;
    const gdcm::DataSet& mTop;
    std::vector<gdcm::SmartPointer<gdcm::SequenceOfItems>> mKeep;
};

void checkPixelData(const std::string& file, const DicomStructure& structure, int frames,
                    std::size_t frameBytes) {
    if (!structure.hasPixelData)
        throw Error(file, "holds no pixel data");
    if (structure.encapsulated) {
        // The first item is the basic offset table; every frame needs a fragment of its own.
        const int fragments = std::max(0, structure.pixelItems - 1);
        if (fragments < frames)
            throw Error(file, "compressed pixel data holds " + std::to_string(fragments) +
                                  " fragments, fewer than its " + std::to_string(frames) +
                                  " frames");
        return;
    }
    const std::uint64_t need = std::uint64_t(frameBytes) * std::uint64_t(frames);
    if (structure.pixelBytes < need)
        throw Error(file, "pixel data holds " + std::to_string(structure.pixelBytes) +
                              " bytes; its " + std::to_string(frames) + " frames need " +
                              std::to_string(need));
}

} // namespace

std::vector<double> parseDicomNumbers(const std::string& text) {
    std::vector<double> out;
    const std::string s = trimmed(text);
    std::size_t begin = 0;
    while (begin <= s.size() && !s.empty()) {
        std::size_t end = s.find('\\', begin);
        if (end == std::string::npos)
            end = s.size();
        std::string item = trimmed(s.substr(begin, end - begin));
        if (!item.empty() && item[0] == '+')
            item.erase(0, 1);
        double v = 0.0;
        const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
        if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() ||
            !std::isfinite(v))
            return {};
        out.push_back(v);
        begin = end + 1;
    }
    return out;
}

std::vector<DicomFrameGeometry> readDicomFrames(const std::string& file, int frames,
                                                std::size_t frameBytes,
                                                const DicomStructure& structure) {
    checkPixelData(file, structure, frames, frameBytes);
    gdcm::Reader reader;
    reader.SetFileName(file.c_str());
    if (!reader.ReadUpToTag(kPixelData))
        throw Error(file, "is marked as DICOM but cannot be read (truncated or damaged)");
    const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
    std::vector<gdcm::SmartPointer<gdcm::SequenceOfItems>> keep;
    const gdcm::SequenceOfItems* perFrame = sequence(ds, kPerFrame, keep);
    if (!perFrame)
        throw Error(file, "is a multi-frame image of " + std::to_string(frames) +
                              " frames without a per-frame functional groups sequence");
    if (perFrame->GetNumberOfItems() != std::size_t(frames))
        throw Error(file, "has " + std::to_string(frames) + " frames but " +
                              std::to_string(perFrame->GetNumberOfItems()) +
                              " per-frame functional group items");
    const gdcm::SequenceOfItems* shared = sequence(ds, kShared, keep);
    const gdcm::DataSet* sharedItem =
        shared && shared->GetNumberOfItems() > 0 ? &shared->GetItem(1).GetNestedDataSet() : nullptr;

    std::vector<DicomFrameGeometry> out(static_cast<std::size_t>(frames));
    for (int f = 0; f < frames; ++f) {
        GroupLookup look({&perFrame->GetItem(std::size_t(f) + 1).GetNestedDataSet(), sharedItem},
                         ds);
        DicomFrameGeometry& g = out[std::size_t(f)];
        const auto pos = look.get(kPlanePosition, kPosition, 3);
        const auto ori = look.get(kPlaneOrientation, kOrientation, 6);
        const auto sp = look.get(kPixelMeasures, kPixelSpacing, 2);
        if ((g.hasPosition = !pos.empty()))
            std::copy(pos.begin(), pos.end(), g.position.begin());
        if ((g.hasOrientation = !ori.empty()))
            std::copy(ori.begin(), ori.end(), g.orientation.begin());
        if ((g.hasSpacing = !sp.empty()))
            std::copy(sp.begin(), sp.end(), g.pixelSpacing.begin());
        const auto one = [&](const gdcm::Tag& group, const gdcm::Tag& tag, double fallback) {
            const auto v = look.get(group, tag, 1);
            return v.empty() ? fallback : v[0];
        };
        g.slope = one(kValueTransformation, kSlope, 1.0);
        g.intercept = one(kValueTransformation, kIntercept, 0.0);
        g.thickness = one(kPixelMeasures, kThickness, 0.0);
        g.sliceSpacing = one(kPixelMeasures, kSliceSpacing, 0.0);
    }
    return out;
}

namespace {

DecodedPixels decodeDicomPixelsPrinting(const std::string& file, int columns, int rows, int frames);

} // namespace

DecodedPixels decodeDicomPixels(const std::string& file, int columns, int rows, int frames) {
    // GDCM and its bundled libjpeg print their own lines ("Corrupt JPEG data: ...") on a
    // damaged stream: a failed decode reports only its one scanvdb::Error.
    core::StderrCapture capture;
    try {
        return decodeDicomPixelsPrinting(file, columns, rows, frames);
    } catch (...) {
        capture.failed();
        throw;
    }
}

namespace {

DecodedPixels decodeDicomPixelsPrinting(const std::string& file, int columns, int rows,
                                        int frames) {
    gdcm::ImageReader reader;
    reader.SetFileName(file.c_str());
    if (!reader.Read()) {
        gdcm::Reader plain;
        plain.SetFileName(file.c_str());
        if (plain.Read() && !plain.GetFile().GetDataSet().FindDataElement(kPixelData))
            throw Error(file, "holds no pixel data");
        throw Error(file, "pixel data cannot be read (truncated or damaged file)");
    }
    const gdcm::Image& image = reader.GetImage();
    const unsigned depth = image.GetNumberOfDimensions() > 2 ? image.GetDimension(2) : 1;
    if (image.GetDimension(0) != unsigned(columns) || image.GetDimension(1) != unsigned(rows) ||
        depth != unsigned(frames))
        throw Error(file, "image size differs from its header");
    const gdcm::PixelFormat& pf = image.GetPixelFormat();
    if (pf.GetSamplesPerPixel() != 1)
        throw Error(file, "is not a grey-scale image");
    const unsigned bits = pf.GetBitsAllocated(); // GDCM asserts on any but whole bytes
    if (bits != 8 && bits != 16 && bits != 32 && bits != 64)
        throw Error(file, "has " + std::to_string(bits) + " bits per sample");
    const std::size_t n = std::size_t(columns) * std::size_t(rows) * std::size_t(frames);
    const std::size_t length = image.GetBufferLength();
    if (length != n * pf.GetPixelSize())
        throw Error(file, "pixel data holds " + std::to_string(length) +
                              " bytes, the image needs " + std::to_string(n * pf.GetPixelSize()));
    DecodedPixels out;
    out.raw.resize(length);
    if (!image.GetBuffer(out.raw.data()))
        throw Error(file,
                    "pixel data cannot be decoded (truncated, damaged or unsupported compression)");
    out.scalarType = int(pf.GetScalarType());
    out.pixelSize = pf.GetPixelSize();
    return out;
}

} // namespace

void convertFrame(const DecodedPixels& pixels, const std::string& file, std::size_t frameVoxels,
                  int frame, double slope, double intercept, float* out) {
    const char* base = pixels.raw.data() + std::size_t(frame) * frameVoxels * pixels.pixelSize;
    auto convert = [&](auto tag) {
        using T = decltype(tag);
        const T* p = reinterpret_cast<const T*>(base);
        for (std::size_t q = 0; q < frameVoxels; ++q)
            out[q] = float(double(p[q]) * slope + intercept);
    };
    switch (gdcm::PixelFormat::ScalarType(pixels.scalarType)) {
    case gdcm::PixelFormat::UINT8:
        return convert(uint8_t{});
    case gdcm::PixelFormat::INT8:
        return convert(int8_t{});
    case gdcm::PixelFormat::UINT16:
        return convert(uint16_t{});
    case gdcm::PixelFormat::INT16:
        return convert(int16_t{});
    case gdcm::PixelFormat::UINT32:
        return convert(uint32_t{});
    case gdcm::PixelFormat::INT32:
        return convert(int32_t{});
    case gdcm::PixelFormat::FLOAT32:
        return convert(float{});
    case gdcm::PixelFormat::FLOAT64:
        return convert(double{});
    default:
        throw Error(file, "unsupported pixel format " +
                              std::string(gdcm::PixelFormat(
                                              gdcm::PixelFormat::ScalarType(pixels.scalarType))
                                              .GetScalarTypeAsString()));
    }
}

} // namespace scanvdb::io
