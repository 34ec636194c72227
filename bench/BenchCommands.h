#pragma once

/// @file BenchCommands.h
/// @brief The benchmarks of `scanvdb_bench`, one function per subcommand.

#include <string>

namespace scanvdb::bench {

struct ConvertBenchOptions {
    std::string mosaic;       ///< the report-size phantom mosaic PNG
    std::string workDir;      ///< where generated inputs are cached
    int stackSize = 1024;     ///< edge of the generated stack (0: skip it)
    int repeats = 5;
    int stackRepeats = 1;
};

int runConvertBench(const ConvertBenchOptions& options);

} // namespace scanvdb::bench
