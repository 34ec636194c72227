/// @file main.cpp
/// @brief `scanvdb_bench`: the benchmarks behind docs/BENCHMARKS.md.

#include "BenchCommands.h"

#include <CLI/CLI.hpp>

#include <openvdb/openvdb.h>

#include <cstdlib>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
    CLI::App app{"scanvdb benchmarks: each prints a Markdown table on stdout"};
    app.require_subcommand(1);
    scanvdb::bench::ConvertBenchOptions conv;
    auto* c =
        app.add_subcommand("convert", "Conversion time and peak memory against the dense baseline");
    c->add_option("--mosaic", conv.mosaic, "Report-size mosaic PNG (required but with --vh)");
    c->add_option("--work", conv.workDir, "Directory for generated inputs")->required();
    c->add_option("--stack", conv.stackSize, "Edge of the generated slice stack (0 skips it)");
    c->add_option("--repeats", conv.repeats, "Runs per method (median reported)");
    c->add_option("--stack-repeats", conv.stackRepeats, "Runs per method on the stack");
    c->add_flag("--vh", conv.vh,
                "Only the Visible-Human-size RGB stack (1871 PNG slices of 2048x1216, made "
                "once in --work), converted with --rgb");
    c->add_option("--vh-scale", conv.vhScale, "Size of --vh's stack as a fraction of full size");
    c->add_option("--vh-threshold", conv.vhThreshold, "--vh's --threshold (drops the gel)");
    c->add_option("--vh-output", conv.vhOutput, "Where --vh writes its .vdb");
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
    scanvdb::bench::RenderBenchOptions ren;
    auto* r = app.add_subcommand("render", "Iso-surface trace throughput on the MRI head, "
                                           "side by side with vdb_tool -iso2ls + vdb_render");
    r->add_option("--head", ren.head, "The MRI head (.den), converted in-process");
    r->add_option("--vdb", ren.vdb, "Render this .vdb instead of converting --head");
    r->add_option("--work", ren.workDir, "Scratch directory: head.vdb, level set, pictures");
    r->add_option("--iso", ren.iso, "Iso-value");
    r->add_option("--width", ren.width, "Image width");
    r->add_option("--height", ren.height, "Image height");
    r->add_option("--threads", ren.threads, "Thread counts to measure (the first is the base)");
    r->add_option("--repeats", ren.repeats, "Runs per configuration (median reported)");
    r->add_flag("!--no-peer", ren.peer, "Skip vdb_tool / vdb_render");
    scanvdb::bench::LargeVdbBenchOptions large;
    auto* l = app.add_subcommand("large", "info and a first render of a large .vdb: time, peak "
                                          "memory and bytes read against the file's size");
    l->add_option("--vdb", large.vdb, "The large .vdb")->required();
    l->add_option("--work", large.workDir, "Scratch directory for the picture");
    l->add_option("--size", large.size, "Picture edge");
    scanvdb::bench::PngBenchOptions png;
    auto* p = app.add_subcommand("png", "PNG encoding time and size: OpenImageIO's defaults "
                                        "against the settings scanvdb ships");
    auto* images = p->add_option("--image", png.images, "A picture to re-encode (repeatable)");
    p->add_option("--repeats", png.repeats, "Encodes per setting (least time kept)");
    p->add_option("--same-pixels", png.samePixels,
                  "Two pictures: exit 0 when their pixels are equal, 1 otherwise")
        ->expected(2)
        ->excludes(images);
    scanvdb::bench::SampleRunBenchOptions runs;
    auto* sr = app.add_subcommand("runs", "SIMD runs of trilinear samples against scalar "
                                          "samples, by run length, on each instruction set");
    sr->add_option("--length", runs.lengths, "Samples per run (repeatable)");
    sr->add_option("--repeats", runs.repeats, "Timed passes (least time kept)");
    try {
        app.parse(argc, argv);
        openvdb::initialize();
        if (*c && conv.vh)
            return scanvdb::bench::runVisibleHumanBench(conv);
        if (*c && conv.mosaic.empty())
            throw CLI::RequiredError("--mosaic");
        if (*c)
            return scanvdb::bench::runConvertBench(conv);
        if (*a)
            return scanvdb::bench::runAccuracyBench(acc);
        if (*r)
            return scanvdb::bench::runRenderBench(ren);
        if (*l)
            return scanvdb::bench::runLargeVdbBench(large);
        if (*p && png.images.empty() && png.samePixels.empty())
            throw CLI::RequiredError("--image or --same-pixels");
        if (*p)
            return scanvdb::bench::runPngBench(png);
        if (*sr)
            return scanvdb::bench::runSampleRunBench(runs);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const std::exception& e) {
        std::cerr << "scanvdb_bench: " << e.what() << "\n";
        return EXIT_FAILURE;
    }
    return EXIT_SUCCESS;
}
