/// @file GifCommand.cpp
/// @brief `scanvdb gif`: numbered frame files (e.g. parts of an animation rendered apart) to
/// one animated GIF.

#include "Commands.h"

#include <scanvdb/core/OutputSet.h>
#include <scanvdb/output/GifAssembly.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace scanvdb::cli {

namespace {

struct GifOptions {
    std::vector<std::string> frames;
    std::string output;
    int fps = 10;
    bool force = false;
};

void run(const GifOptions& o) {
    core::OutputSet outputs(o.force);
    for (const std::string& frame : o.frames)
        outputs.protectInput(frame);
    output::assembleGif(outputs, o.output, o.frames, o.fps);
    outputs.commit();
    std::printf("%zu frames -> %s\n", o.frames.size(), o.output.c_str());
}

} // namespace

void addGifCommand(CLI::App& app) {
    auto opts = std::make_shared<GifOptions>();
    CLI::App* cmd = app.add_subcommand(
        "gif", "Assemble frame files (numbered PNG or EXR, in the order given) into an "
               "animated GIF");
    cmd->footer("Example:\n  scanvdb render head.vdb -o f_####.png --frames 36 --sweep azimuth "
                "0,350 --only 0-17\n  scanvdb render head.vdb -o f_####.png --frames 36 "
                "--sweep azimuth 0,350 --only 18-35\n  scanvdb gif f_*.png -o spin.gif");
    GifOptions& o = *opts;
    cmd->add_option("frames", o.frames,
                    "Frame files in order (a shell glob of zero-padded numbers sorts right)")
        ->required();
    cmd->add_option("-o,--output", o.output, "Output .gif")->required();
    cmd->add_option("--fps", o.fps, "Frames per second (as render's --fps)")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    cmd->add_flag("--force", o.force, "Overwrite an existing output");
    cmd->callback([opts]() { run(*opts); });
}

} // namespace scanvdb::cli
