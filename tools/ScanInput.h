#pragma once

/// @file ScanInput.h
/// @brief The options that say how a scan is read and made into a grid, shared by `convert`
/// (which writes the grid) and `view` (which converts in memory): one set of flags, one
/// mapping to the library's source and build options.

#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/volume/GridBuilder.h>

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace scanvdb::cli {

struct ScanInputOptions {
    std::vector<std::string> inputs;
    std::string tile, tiles;
    int slices = 0, gutter = 0;
    io::ChannelChoice channel = io::ChannelChoice::Auto;
    std::string raw;
    /// Raw layout details; unset: not given (u8, little endian, no header).
    std::optional<io::SampleType> rawType;
    std::optional<io::Endian> endian;
    std::optional<std::size_t> headerBytes;
    std::string spacing, origin; ///< empty: 1,1,1 and 0,0,0, or the scan's own geometry
    io::WorldFrame world = io::WorldFrame::LPS;
    std::string series;
    bool allowGaps = false;
    int volume = -1;
    std::string scale, offset;
    bool rawValues = false;
    std::string threshold = "auto";
    std::string isoRange;
    int halo = 2;
    std::string name = "density";
};

/// Registers the scan options (layout, values, band, grid name) on @a cmd; not the inputs.
void addScanInputOptions(CLI::App& cmd, ScanInputOptions& o);

io::SourceOptions sourceOptions(const ScanInputOptions& o);
volume::BuildOptions buildOptions(const ScanInputOptions& o, const io::VolumeInfo& info);

/// The scan options that differ from their defaults, as command-line arguments (for a
/// command line that repeats the conversion); the inputs are not included.
std::vector<std::string> scanInputArguments(const ScanInputOptions& o);

} // namespace scanvdb::cli
