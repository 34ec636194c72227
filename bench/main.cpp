/// @file main.cpp
/// @brief `scanvdb_bench`: the benchmarks behind docs/BENCHMARKS.md.

#include "BenchCommands.h"

#include <CLI/CLI.hpp>

#include <openvdb/openvdb.h>

#include <cstdlib>
#include <exception>
#include <iostream>

int main(int argc, char** argv)
{
    CLI::App app{"scanvdb benchmarks: each prints a Markdown table on stdout"};
    app.require_subcommand(1);
    scanvdb::bench::ConvertBenchOptions conv;
    auto* c = app.add_subcommand("convert", "Conversion time and peak memory against the dense baseline");
    c->add_option("--mosaic", conv.mosaic, "Report-size mosaic PNG")->required();
    c->add_option("--work", conv.workDir, "Directory for generated inputs")->required();
    c->add_option("--stack", conv.stackSize, "Edge of the generated slice stack (0 skips it)");
    c->add_option("--repeats", conv.repeats, "Runs per method (median reported)");
    c->add_option("--stack-repeats", conv.stackRepeats, "Runs per method on the stack");
    scanvdb::bench::AccuracyBenchOptions acc;
    auto* a = app.add_subcommand("accuracy", "Speed against error: floors, normals, the peer; "
                                             "writes docs/BENCHMARKS.md, accuracy.csv and .png");
    a->add_option("--out", acc.outDir, "Directory of BENCHMARKS.md, accuracy.csv, accuracy.png");
    a->add_option("--work", acc.workDir, "Scratch directory for the peer's files");
    a->add_option("--head", acc.head, "The MRI head (.den); empty skips it");
    a->add_option("--size", acc.size, "Image edge (rays per scene = size^2)");
    a->add_option("--repeats", acc.repeats, "Timed passes per setting (best kept)");
    a->add_option("--floor-points", acc.floorPoints, "True surface points per scene");
    a->add_option("--steps", acc.steps, "March steps (voxels) of the HDDA marches");
    a->add_option("--plot-script", acc.plotScript, "gnuplot script (empty: no plot)");
    a->add_option("--notes", acc.notesFile, "Markdown placed atop the section");
    a->add_flag("!--no-peer", acc.peer, "Skip vdb_tool / vdb_render");
    try {
        app.parse(argc, argv);
        openvdb::initialize();
        if (*c) return scanvdb::bench::runConvertBench(conv);
        if (*a) return scanvdb::bench::runAccuracyBench(acc);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const std::exception& e) {
        std::cerr << "scanvdb_bench: " << e.what() << "\n";
        return EXIT_FAILURE;
    }
    return EXIT_SUCCESS;
}
