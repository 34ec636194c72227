#include "Progress.h"

#include <cstdio>
#include <unistd.h>

namespace scanvdb::cli {

ProgressBar::ProgressBar(std::string label)
    : mLabel(std::move(label)), mEnabled(::isatty(2) == 1) {}

ProgressBar::~ProgressBar() {
    if (mEnabled && mLastPercent >= 0)
        std::fprintf(stderr, "\r\033[K");
}

void ProgressBar::update(long done, long total) {
    if (!mEnabled || total <= 0)
        return;
    const int percent = int(100 * done / total);
    if (percent == mLastPercent)
        return;
    mLastPercent = percent;
    constexpr int kWidth = 30;
    const int filled = kWidth * percent / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", mLabel.c_str(), filled,
                 "##############################", kWidth - filled, "", percent);
    std::fflush(stderr);
}

} // namespace scanvdb::cli
