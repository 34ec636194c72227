/// @file ScanInput.cpp
/// @brief The scan options of `convert` and `view`.

#include "ScanInput.h"
#include "OptionParsing.h"

#include <scanvdb/core/Error.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <tuple>

namespace scanvdb::cli {

void addScanInputOptions(CLI::App& cmd, ScanInputOptions& o) {
    CLI::App* c = &cmd;
    auto* mosaic = c->add_option_group("mosaic", "Slice mosaic layout");
    mosaic->add_option("--tile", o.tile, "Tile size WxH in pixels");
    mosaic->add_option("--tiles", o.tiles, "Tile counts COLSxROWS");
    mosaic->add_option("--slices", o.slices, "Number of slices (a last row that is not full)")
        ->check(wholeNumberIn(1, 1000000));
    mosaic->add_option("--gutter", o.gutter, "Pixels between adjacent tiles")
        ->check(wholeNumberIn(0, 1000000));
    addEnumOption(c, "--channel", o.channel, io::kChannelNames,
                  "Channel of colour images (auto: the gray channel, luma for RGB)",
                  {io::ChannelChoice::Rgb});
    auto* raw = c->add_option_group("raw", "Raw volume");
    raw->add_option("--raw", o.raw, "Raw volume dimensions X,Y,Z");
    // The table also names the types other readers meet (u32, f16); a raw volume holds none.
    std::vector<io::SampleType> notRaw;
    for (const auto& entry : io::kSampleTypeNames.entries())
        if (!io::isRawType(entry.first))
            notRaw.push_back(entry.first);
    addEnumOption(raw, "--type", o.rawType, io::kSampleTypeNames, "Raw sample type", notRaw);
    addEnumOption(raw, "--endian", o.endian, io::kEndianNames, "Raw byte order");
    raw->add_option("--header-bytes", o.headerBytes, "Bytes to skip before the samples")
        ->check(wholeNumberIn(0, std::numeric_limits<long>::max())); // "-1" would wrap
    c->add_option("--spacing", o.spacing,
                  "Voxel size SX,SY,SZ in world units (e.g. mm; default 1,1,1; refused for "
                  "DICOM/NIfTI/NRRD, which carry their own)");
    c->add_option("--origin", o.origin,
                  "World position X,Y,Z of voxel (0,0,0) (default 0,0,0; refused for "
                  "DICOM/NIfTI/NRRD)");
    auto* scanner =
        c->add_option_group("scanner", "DICOM series, NIfTI and NRRD (docs/CONVERT.md)");
    scanner->add_option("--series", o.series,
                        "DICOM series to read: its UID or its number in `scanvdb info DIR` "
                        "(default: the one with most files)");
    scanner->add_flag("--allow-gaps", o.allowGaps,
                      "Fill missing DICOM slices with the smallest value beside the gap instead "
                      "of refusing");
    scanner->add_option("--volume", o.volume, "Time point T of a 4D NIfTI (from 0)")
        ->check(wholeNumberIn(0, 1000000));
    addEnumOption(scanner, "--world", o.world, io::kWorldFrameNames,
                  "World frame of scanner geometry: LPS (DICOM) or RAS (NIfTI, Slicer)");
    c->add_option("--scale", o.scale,
                  "value = stored * scale + offset (default: 1/type max for integers)");
    c->add_option("--offset", o.offset, "value = stored * scale + offset (default 0)");
    c->add_flag("--raw-values", o.rawValues, "Keep stored values (e.g. Hounsfield units)");
    c->add_option("--threshold", o.threshold,
                  "Values below T become inactive (with a halo); 'none' keeps all; default "
                  "'auto': 0.05 for integer scans mapped to [0,1], none otherwise");
    c->add_option("--iso-range", o.isoRange, "Keep only what iso-values in [A,B] need: A,B");
    c->add_option("--halo", o.halo, "Voxel rings kept around the band (see docs)")
        ->check(CLI::Range(0, 8));
    c->add_option("--name", o.name, "Grid name")->capture_default_str();
}

namespace {

/// The largest raw dimension accepted (a sanity bound: no scanner makes more).
constexpr int kMaxRawDim = 1000000;

} // namespace

io::SourceOptions sourceOptions(const ScanInputOptions& o) {
    io::SourceOptions s;
    s.inputs = o.inputs;
    s.channel = o.channel;
    if (!o.tile.empty())
        std::tie(s.mosaic.tileWidth, s.mosaic.tileHeight) = parseSize(o.tile, "--tile");
    if (!o.tiles.empty())
        std::tie(s.mosaic.columns, s.mosaic.rows) = parseSize(o.tiles, "--tiles");
    s.dicom.series = o.series;
    s.dicom.allowGaps = o.allowGaps;
    s.volume = o.volume;
    s.mosaic.slices = o.slices;
    s.mosaic.gutter = o.gutter;
    if ((o.slices > 0 || o.gutter > 0) && !s.isMosaic())
        throw Error("--slices/--gutter", "only apply to a mosaic (give --tile or --tiles)");
    // Options that would be ignored are refused: the user meant something by them.
    const bool den = o.raw.empty() && o.inputs.size() == 1 &&
                     std::filesystem::path(o.inputs[0]).extension() == ".den";
    if (o.raw.empty()) {
        if (o.rawType)
            throw Error("--type", "only applies with --raw X,Y,Z");
        if (o.endian)
            throw Error("--endian", "only applies with --raw X,Y,Z");
        if (o.headerBytes)
            throw Error("--header-bytes", "only applies with --raw X,Y,Z");
    }
    if ((den || !o.raw.empty()) && o.channel != io::ChannelChoice::Auto)
        throw Error("--channel", std::string("only applies to colour images; ") +
                                     (den ? "a .den file" : "a raw volume") +
                                     " has one value per voxel");
    if (den && s.isMosaic())
        throw Error("--tile/--tiles", "only apply to a mosaic image; a .den file is a volume");
    if (!o.raw.empty()) {
        const auto dims = parseNumbers<3>(o.raw, "--raw");
        io::RawLayout layout;
        int* d[3] = {&layout.nx, &layout.ny, &layout.nz};
        for (int a = 0; a < 3; ++a) {
            if (dims[a] < 1 || dims[a] > kMaxRawDim || dims[a] != std::floor(dims[a]))
                throw Error("--raw", "each dimension must be a whole number from 1 to " +
                                         std::to_string(kMaxRawDim) + ", got '" + o.raw + "'");
            *d[a] = int(dims[a]);
        }
        layout.type = o.rawType.value_or(io::SampleType::UInt8);
        layout.endian = o.endian.value_or(io::Endian::Little);
        layout.headerBytes = o.headerBytes.value_or(0);
        s.raw = layout;
    }
    return s;
}

volume::BuildOptions buildOptions(const ScanInputOptions& o, const io::VolumeInfo& info) {
    volume::BuildOptions b;
    b.gridName = o.name;
    if (info.indexToWorld) {
        // A scanner's geometry places the scan in the patient; a user's spacing or origin would
        // silently contradict it, so they are refused rather than mixed in.
        for (const auto& [flag, text] :
             {std::pair{"--spacing", &o.spacing}, {"--origin", &o.origin}})
            if (!text->empty())
                throw Error(flag, "the " + info.format +
                                      " input carries its own geometry (spacing, origin, "
                                      "orientation); it cannot be overridden");
        b.indexToWorld = io::convertFrame(*info.indexToWorld, o.world);
        b.worldFrame = o.world;
        const io::Affine& m = *b.indexToWorld;
        b.spacing =
            openvdb::Vec3d(io::axisSpacing(m, 0), io::axisSpacing(m, 1), io::axisSpacing(m, 2));
        b.origin = openvdb::Vec3d(m[3], m[7], m[11]);
    } else {
        if (o.world != io::WorldFrame::LPS)
            throw Error("--world",
                        "only applies to inputs with patient geometry (DICOM, NIfTI, NRRD)");
        const auto sp = parseNumbers<3>(o.spacing.empty() ? "1,1,1" : o.spacing, "--spacing");
        const auto org = parseNumbers<3>(o.origin.empty() ? "0,0,0" : o.origin, "--origin");
        b.spacing = openvdb::Vec3d(sp[0], sp[1], sp[2]);
        b.origin = openvdb::Vec3d(org[0], org[1], org[2]);
    }

    const bool customMapping = o.rawValues || !o.scale.empty() || !o.offset.empty();
    if (o.rawValues && (!o.scale.empty() || !o.offset.empty()))
        throw Error("--raw-values", "excludes --scale and --offset");
    b.mapping = o.rawValues || info.physicalValues ? volume::ValueMapping{}
                                                   : volume::defaultMapping(info.type);
    if (!o.scale.empty())
        b.mapping.scale = parseNumber(o.scale, "--scale");
    if (!o.offset.empty())
        b.mapping.offset = parseNumber(o.offset, "--offset");
    if (b.mapping.scale == 0.0)
        throw Error("--scale", "must not be zero");

    if (!o.isoRange.empty()) {
        if (o.threshold != "auto")
            throw Error("--iso-range", "excludes --threshold");
        const auto r = parseNumbers<2>(o.isoRange, "--iso-range");
        if (r[0] > r[1])
            throw Error("--iso-range", "needs A <= B, got '" + o.isoRange + "'");
        b.lower = float(r[0]);
        b.upper = float(r[1]);
    } else if (o.threshold == "auto") {
        b.lower = volume::automaticLowerBound(info.type, !customMapping && !info.physicalValues);
    } else if (o.threshold != "none") {
        b.lower = float(parseNumber(o.threshold, "--threshold"));
    }
    b.halo = o.halo;
    return b;
}

std::vector<std::string> scanInputArguments(const ScanInputOptions& o) {
    const ScanInputOptions d;
    std::vector<std::string> a;
    auto add = [&a](const char* flag, const std::string& value) {
        a.push_back(flag);
        a.push_back(value);
    };
    if (!o.tile.empty())
        add("--tile", o.tile);
    if (!o.tiles.empty())
        add("--tiles", o.tiles);
    if (o.slices != d.slices)
        add("--slices", std::to_string(o.slices));
    if (o.gutter != d.gutter)
        add("--gutter", std::to_string(o.gutter));
    if (o.channel != d.channel)
        add("--channel", io::kChannelNames.name(o.channel));
    if (!o.raw.empty())
        add("--raw", o.raw);
    if (o.rawType)
        add("--type", io::kSampleTypeNames.name(*o.rawType));
    if (o.endian)
        add("--endian", io::kEndianNames.name(*o.endian));
    if (o.headerBytes)
        add("--header-bytes", std::to_string(*o.headerBytes));
    if (!o.series.empty())
        add("--series", o.series);
    if (o.allowGaps)
        a.push_back("--allow-gaps");
    if (o.volume != d.volume)
        add("--volume", std::to_string(o.volume));
    if (o.world != d.world)
        add("--world", io::kWorldFrameNames.name(o.world));
    if (o.spacing != d.spacing)
        add("--spacing", o.spacing);
    if (o.origin != d.origin)
        add("--origin", o.origin);
    if (!o.scale.empty())
        add("--scale", o.scale);
    if (!o.offset.empty())
        add("--offset", o.offset);
    if (o.rawValues)
        a.push_back("--raw-values");
    if (o.threshold != d.threshold)
        add("--threshold", o.threshold);
    if (!o.isoRange.empty())
        add("--iso-range", o.isoRange);
    if (o.halo != d.halo)
        add("--halo", std::to_string(o.halo));
    if (o.name != d.name)
        add("--name", o.name);
    return a;
}

} // namespace scanvdb::cli
