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
    try {
        app.parse(argc, argv);
        openvdb::initialize();
        if (*c) return scanvdb::bench::runConvertBench(conv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const std::exception& e) {
        std::cerr << "scanvdb_bench: " << e.what() << "\n";
        return EXIT_FAILURE;
    }
    return EXIT_SUCCESS;
}
