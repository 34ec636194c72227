#pragma once

/// @file StderrCapture.h
/// @brief Keeping what image libraries print out of a run's one line of error.

#include <string>

namespace scanvdb::core {

/// While alive, file descriptor 2 points at a scratch file. libpng (through OIIO 2.4's PNG
/// reader, which installs no error handler on its read callback) prints its own lines to
/// stderr on a truncated file; we report the failure as one scanvdb::Error instead. What a
/// successful read prints (warnings) is passed on when the last capture ends. Captures nest
/// across threads (stacks decode slices in parallel): the first redirects, the last restores.
class StderrCapture {
public:
    StderrCapture();
    ~StderrCapture();
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;

    /// The read failed: what the libraries printed is replaced by the exception's message.
    void failed() { mFailed = true; }

private:
    bool mFailed = false;
};

/// The first line of @a text ("unknown error" when it has none): OIIO joins the errors of one
/// call with newlines, and the first names the cause.
std::string firstLine(const std::string& text);

} // namespace scanvdb::core
