#pragma once

/// @file BenchSupport.h
/// @brief Timing and peak-memory measurement shared by the benchmarks.
///
/// Peak memory is per method: each measured run happens in a forked child whose maximum
/// resident set size the parent reads from wait4(), so one method's peak never hides
/// another's. Times are the median of several runs; ratios are against a baseline measured
/// in the same process run, because these machines are noisy.

#include <functional>
#include <string>

namespace scanvdb::bench {

/// What a measured method hands back from its child: a checksum (so the work cannot be
/// dropped, and methods can be compared for equal output) and the size of what it built.
struct WorkResult {
    double checksum = 0.0;
    double outputBytes = 0.0;
};

struct Measurement {
    double medianSeconds = 0.0;
    double minSeconds = 0.0;
    long peakRssKiB = 0; ///< of the child process that ran the method
    WorkResult result;
};

/// Runs @a work @a repeats times in one forked child (timing each), returns the median time,
/// the child's peak RSS and the last run's result.
/// @warning Fork before the parent starts TBB or OIIO threads: only the child may use them.
Measurement measureInChild(const std::function<WorkResult()>& work, int repeats);

std::string formatSeconds(double s);
std::string formatMiB(double kib);

} // namespace scanvdb::bench
