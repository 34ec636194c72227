/// @file PngBench.cpp
/// @brief `scanvdb_bench png --image A.png [--image B.png ...]`: what a PNG's compression
/// settings cost. Each picture is decoded once, then encoded in memory (no disk in the timing)
/// with OpenImageIO's defaults, with the two encodings scanvdb ships (output::kPngFileEncoding,
/// output::kPngFrameEncoding) and with neighbours of them; every encoding is decoded again and
/// compared with the picture, so that a setting that lost pixels would show. With
/// `--same-pixels A B` it compares two pictures' pixels instead.

#include "BenchCommands.h"

#include <scanvdb/output/ImageWriter.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace scanvdb::bench {

namespace {

struct Setting {
    std::string name;
    std::optional<output::PngEncoding> encoding; ///< none: OpenImageIO's defaults
};

struct Picture {
    OIIO::ImageSpec spec;
    std::vector<unsigned char> pixels;
};

Picture readPicture(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in)
        throw std::runtime_error(path + ": " + OIIO::geterror());
    Picture p;
    p.spec = in->spec();
    p.pixels.resize(p.spec.image_bytes());
    if (!in->read_image(0, 0, 0, p.spec.nchannels, OIIO::TypeDesc::UINT8, p.pixels.data()))
        throw std::runtime_error(path + ": " + in->geterror());
    return p;
}

std::vector<unsigned char> encode(const Picture& p, const Setting& s) {
    auto out = OIIO::ImageOutput::create("bench.png");
    if (!out)
        throw std::runtime_error("no PNG writer: " + OIIO::geterror());
    OIIO::ImageSpec spec(p.spec.width, p.spec.height, p.spec.nchannels, OIIO::TypeDesc::UINT8);
    if (s.encoding) {
        spec.attribute("png:compressionLevel", s.encoding->zlibLevel);
        spec.attribute("png:filter", s.encoding->rowFilter);
    }
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    if (!out->set_ioproxy(&proxy) || !out->open("bench.png", spec) ||
        !out->write_image(OIIO::TypeDesc::UINT8, p.pixels.data()) || !out->close())
        throw std::runtime_error("encoding failed: " + out->geterror());
    return bytes;
}

/// True when @a png decodes to @a p's pixels.
bool sameAfterDecoding(const Picture& p, std::vector<unsigned char>& png) {
    OIIO::Filesystem::IOMemReader proxy(png.data(), png.size());
    auto in = OIIO::ImageInput::open("bench.png", nullptr, &proxy);
    if (!in)
        return false;
    std::vector<unsigned char> back(p.pixels.size());
    return in->read_image(0, 0, 0, p.spec.nchannels, OIIO::TypeDesc::UINT8, back.data()) &&
           back == p.pixels;
}

std::string filterName(int filter) {
    switch (filter) {
    case 0x08:
        return "none";
    case 0x10:
        return "sub";
    case 0x20:
        return "up";
    case 0x40:
        return "average";
    case 0x80:
        return "Paeth";
    case 0xF8:
        return "adaptive (all five)";
    }
    return "filters " + std::to_string(filter);
}

Setting setting(const std::string& what, output::PngEncoding e) {
    return {what + "level " + std::to_string(e.zlibLevel) + ", " + filterName(e.rowFilter), e};
}

} // namespace

int runPngBench(const PngBenchOptions& options) {
    if (!options.samePixels.empty()) {
        const Picture a = readPicture(options.samePixels.at(0)),
                      b = readPicture(options.samePixels.at(1));
        const bool same = a.spec.width == b.spec.width && a.spec.height == b.spec.height &&
                          a.spec.nchannels == b.spec.nchannels && a.pixels == b.pixels;
        std::cout << (same ? "same pixels" : "the pixels differ") << "\n";
        return same ? 0 : 1;
    }
    const std::vector<Setting> settings{
        {"OpenImageIO default (level 6, adaptive)", std::nullopt},
        setting("shipped for files: ", output::kPngFileEncoding),
        setting("shipped for viewer frames: ", output::kPngFrameEncoding),
        setting("", {6, 0x20}),
        setting("", {1, 0x08}),
        setting("", {3, 0x08}),
        setting("", {3, 0x80}),
        setting("", {3, 0xF8}),
    };
    std::cout << "| picture | size | encoding | ms (best of " << options.repeats
              << ") | KiB | time / default | size / default | lossless |\n"
              << "|---|---|---|---:|---:|---:|---:|---|\n";
    for (const std::string& path : options.images) {
        const Picture p = readPicture(path);
        double baseSeconds = 0.0, baseBytes = 0.0;
        for (const Setting& s : settings) {
            double best = 1e30;
            std::vector<unsigned char> png;
            for (int r = 0; r < std::max(options.repeats, 1); ++r) {
                const auto t0 = std::chrono::steady_clock::now();
                png = encode(p, s);
                best = std::min(
                    best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            }
            if (!s.encoding) {
                baseSeconds = best;
                baseBytes = double(png.size());
            }
            const bool lossless = sameAfterDecoding(p, png);
            char line[512];
            std::snprintf(line, sizeof line,
                          "| %s | %dx%d | %s | %.1f | %.0f | %.2f | %.2f | %s |\n", path.c_str(),
                          p.spec.width, p.spec.height, s.name.c_str(), best * 1e3,
                          double(png.size()) / 1024.0, best / baseSeconds,
                          double(png.size()) / baseBytes, lossless ? "yes" : "NO");
            std::cout << line;
            if (!lossless)
                throw std::runtime_error(path + ": '" + s.name + "' did not decode to the picture");
        }
    }
    return 0;
}

} // namespace scanvdb::bench
