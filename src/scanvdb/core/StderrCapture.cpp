#include <scanvdb/core/StderrCapture.h>

#include <cstdio>
#include <mutex>
#include <unistd.h>

namespace scanvdb::core {

namespace {

struct State {
    int depth = 0;
    int saved = -1;
    std::FILE* scratch = nullptr;
    bool failed = false;
};

std::mutex& captureMutex() {
    static std::mutex m;
    return m;
}

State& captureState() {
    static State s;
    return s;
}

} // namespace

StderrCapture::StderrCapture() {
    std::lock_guard<std::mutex> lock(captureMutex());
    State& s = captureState();
    if (s.depth++ > 0)
        return;
    std::fflush(stderr);
    s.scratch = std::tmpfile();
    s.saved = s.scratch ? ::dup(2) : -1;
    if (s.saved >= 0)
        ::dup2(::fileno(s.scratch), 2);
}

StderrCapture::~StderrCapture() {
    std::lock_guard<std::mutex> lock(captureMutex());
    State& s = captureState();
    if (mFailed)
        s.failed = true;
    if (--s.depth > 0)
        return;
    std::fflush(stderr);
    if (s.saved >= 0) {
        ::dup2(s.saved, 2);
        ::close(s.saved);
    }
    if (s.scratch) {
        if (!s.failed) {
            std::rewind(s.scratch);
            char buf[4096];
            std::size_t n;
            while ((n = std::fread(buf, 1, sizeof(buf), s.scratch)) > 0)
                std::fwrite(buf, 1, n, stderr);
        }
        std::fclose(s.scratch);
    }
    s = State{};
}

std::string firstLine(const std::string& text) {
    const std::string line = text.substr(0, text.find('\n'));
    return line.empty() ? "unknown error" : line;
}

} // namespace scanvdb::core
