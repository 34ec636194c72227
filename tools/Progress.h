#pragma once

/// @file Progress.h
/// @brief A one-line progress bar on stderr, drawn only when stderr is a terminal.

#include <string>

namespace scanvdb::cli {

class ProgressBar {
public:
    explicit ProgressBar(std::string label);
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    /// Redraws when the whole percentage changes; a no-op when stderr is not a terminal.
    void update(long done, long total);

private:
    std::string mLabel;
    bool mEnabled;
    int mLastPercent = -1;
};

} // namespace scanvdb::cli
