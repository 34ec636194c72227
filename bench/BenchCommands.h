#pragma once

/// @file BenchCommands.h
/// @brief The benchmarks of `scanvdb_bench`, one function per subcommand.

#include <string>
#include <vector>

namespace scanvdb::bench {

struct ConvertBenchOptions {
    std::string mosaic;   ///< the 256x256x100 phantom mosaic PNG
    std::string workDir;  ///< where generated inputs are cached
    int stackSize = 1024; ///< edge of the generated stack (0: skip it)
    int repeats = 5;
    int stackRepeats = 1;
    bool vh = false;          ///< only the Visible-Human-size colour stack (VisibleHumanBench)
    double vhScale = 1.0;     ///< its size as a fraction of 2048x1216x1871 (1: full size)
    double vhThreshold = 0.2; ///< the density band's lower bound: drops the gel
    std::string vhOutput = "/tmp/scanvdb-vh/vh.vdb";
};

int runConvertBench(const ConvertBenchOptions& options);
int runVisibleHumanBench(const ConvertBenchOptions& options);

/// Options of `scanvdb_bench accuracy` (see AccuracyBench.cpp and docs/BENCHMARKS.md).
struct AccuracyBenchOptions {
    std::string outDir = "docs";                   ///< BENCHMARKS.md, accuracy.csv, accuracy.png
    std::string workDir = "/tmp/scanvdb-accuracy"; ///< the peer's VDB and EXR files
    std::string head = "/usr/share/doc/libvolpack1-dev/examples/brainsmall.den";
    std::string plotScript = "bench/accuracy_plot.gp";
    std::string notesFile = "bench/AccuracyNotes.md"; ///< conclusions placed atop the section
    int size = 128;                                   ///< image edge: size^2 rays per scene
    int repeats = 2;                                  ///< timed passes per setting (best kept)
    int floorPoints = 2000;                           ///< true surface points per scene
    std::vector<double> steps{1.0, 0.5, 0.25};
    bool peer = true;
};

int runAccuracyBench(const AccuracyBenchOptions& options);

/// Options of `scanvdb_bench render` (see RenderBench.cpp and docs/BENCHMARKS.md).
struct RenderBenchOptions {
    std::string head = "samples/data/brainsmall.den"; ///< converted in-process, like convert
    std::string vdb;                                  ///< a .vdb to render instead of @a head
    std::string workDir = "/tmp/scanvdb-render";      ///< head.vdb, the level set, pictures
    double iso = 0.3;
    int width = 512, height = 512;
    std::vector<int> threads{1, 2};
    int repeats = 3;
    bool peer = true;
};

int runRenderBench(const RenderBenchOptions& options);

/// Options of `scanvdb_bench large` (see LargeVdbBench.cpp and docs/BENCHMARKS.md).
struct LargeVdbBenchOptions {
    std::string vdb;                            ///< the large .vdb
    std::string workDir = "/tmp/scanvdb-large"; ///< the rendered picture
    int size = 512;                             ///< picture edge
};

int runLargeVdbBench(const LargeVdbBenchOptions& options);

/// Options of `scanvdb_bench png` (see PngBench.cpp and docs/BENCHMARKS.md).
struct PngBenchOptions {
    std::vector<std::string> images; ///< 8-bit pictures to re-encode
    int repeats = 5;                 ///< encodes per setting (the least time kept)
    /// Instead: two pictures to compare pixel by pixel (exit 0 when their pixels are equal),
    /// for A/B runs of binaries that encode differently (bench/ab_trace.sh).
    std::vector<std::string> samePixels;
};

int runPngBench(const PngBenchOptions& options);

/// Options of `scanvdb_bench runs` (see SampleRunBench.cpp and docs/BENCHMARKS.md).
struct SampleRunBenchOptions {
    std::vector<int> lengths{2, 4, 6, 8, 12}; ///< samples per run
    int repeats = 30;                         ///< timed passes (the least time kept)
};

int runSampleRunBench(const SampleRunBenchOptions& options);

} // namespace scanvdb::bench
