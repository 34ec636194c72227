/// @file ViewCommand.cpp
/// @brief `scanvdb view`: the interactive explorer, served to a browser on this machine.

#include "Commands.h"
#include "Progress.h"
#include "ScanInput.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/render/Window.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/view/Server.h>
#include <scanvdb/view/ViewSession.h>
#include <scanvdb/volume/GridBuilder.h>

#include <atomic>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <pthread.h>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>

extern char** environ;

namespace scanvdb::cli {

namespace {

struct ViewOptions : ScanInputOptions {
    std::string grid;
    std::string window;
    std::string host = "127.0.0.1";
    int port = 0;
    bool open = false;
};

bool isVdb(const ViewOptions& o) {
    return o.inputs.size() == 1 && std::filesystem::path(o.inputs[0]).extension() == ".vdb";
}

store::FloatGridRead loadGrid(const ViewOptions& o) {
    if (isVdb(o)) {
        if (!scanInputArguments(o).empty())
            throw Error(o.inputs[0], "scan options (" + scanInputArguments(o)[0] +
                                         " ...) do not apply to a .vdb file");
        // The preview's coarse copy reads every voxel: all now, and the recorded range spares
        // the scene its pass over them.
        return store::readVdbFloatGrid(o.inputs[0], o.grid, store::LeafLoading::Now);
    }
    if (!o.grid.empty())
        throw Error("--grid", "only applies to a .vdb input");
    auto source = io::openSource(sourceOptions(o));
    volume::BuildOptions build = buildOptions(o, source->info());
    ProgressBar bar("converting");
    build.progress = [&bar](int done, int total) { bar.update(done, total); };
    store::FloatGridRead built;
    built.grid = volume::buildGrid(*source, build);
    return built;
}

/// Quotes @a s for a POSIX shell when it holds anything but plain characters.
std::string shellQuote(const std::string& s) {
    bool plain = !s.empty();
    for (char c : s) {
        if (!(std::isalnum(static_cast<unsigned char>(c)) ||
              std::string("_./,=:+-").find(c) != std::string::npos))
            plain = false;
    }
    if (plain)
        return s;
    std::string q = "'";
    for (char c : s)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

/// The shortest text that reads back as exactly @a v.
std::string exact(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v);
    return std::string(buf, r.ptr);
}

std::string exact(const render::Vec3d& v) {
    return exact(v.x()) + "," + exact(v.y()) + "," + exact(v.z());
}

/// `scanvdb render` arguments for the frame (after the input and -o).
std::vector<std::string> renderArguments(const view::FrameRequest& r, const view::FrameSetup& f) {
    std::vector<std::string> a{"--mode", render::kModeNames.name(r.mode)};
    const render::CameraSettings& c = f.camera;
    a.insert(a.end(), {"--size", std::to_string(c.width) + "x" + std::to_string(c.height)});
    if (f.settings.window)
        a.insert(a.end(), {"--window", r.windowText});
    if (r.mode == render::Mode::Slice) {
        const char* axes[] = {"x", "y", "z"};
        a.insert(a.end(), {"--axis", axes[r.axis]});
        if (r.slice)
            a.insert(a.end(), {"--index", std::to_string(*r.slice)});
        return a;
    }
    if (render::isIsoMode(r.mode)) {
        a.insert(a.end(), {"--iso", exact(r.iso), "--filter", render::kFilterNames.name(r.filter)});
        if (r.mode != render::Mode::Iso)
            a.insert(a.end(), {"--gradient", render::kGradientNames.name(r.gradient)});
    }
    const bool persp = c.projection == render::Projection::Perspective;
    a.insert(a.end(), {"--camera", persp ? "persp" : "ortho"});
    if (persp)
        a.insert(a.end(), {"--fov", exact(c.fovDeg)});
    if (c.eye) {
        a.insert(a.end(), {"--eye", exact(*c.eye), "--lookat", exact(*c.lookAt)});
        if (c.frame)
            a.insert(a.end(), {"--frame", exact(*c.frame)});
    } else {
        a.insert(a.end(), {"--azimuth", exact(c.azimuthDeg), "--elevation", exact(c.elevationDeg)});
    }
    a.insert(a.end(), {"--zoom", exact(c.zoom)});
    return a;
}

/// The batch command that renders the frame: `scanvdb render` on the .vdb, or on the grid
/// `scanvdb convert` makes from the scan with the same options.
std::string commandLine(const ViewOptions& o, const std::string& gridName,
                        const view::FrameRequest& r, const view::FrameSetup& f) {
    std::vector<std::string> words;
    std::string vdb;
    if (isVdb(o)) {
        vdb = o.inputs[0];
    } else {
        // Named after the input ("slices/" -> slices.vdb), in the current folder.
        std::string in = o.inputs[0];
        while (in.size() > 1 && in.back() == '/')
            in.pop_back();
        const std::string stem = std::filesystem::path(in).stem().string();
        vdb = (stem.empty() || stem == "." || stem == "..") ? "view.vdb" : stem + ".vdb";
        words = {"scanvdb", "convert"};
        words.insert(words.end(), o.inputs.begin(), o.inputs.end());
        for (const std::string& s : scanInputArguments(o))
            words.push_back(s);
        words.insert(words.end(), {"-o", vdb, "&&"});
    }
    words.insert(words.end(), {"scanvdb", "render", vdb, "--grid", gridName, "-o", "view.png"});
    for (const std::string& s : renderArguments(r, f))
        words.push_back(s);
    std::string line;
    for (const std::string& w : words)
        line += (line.empty() ? "" : " ") + (w == "&&" ? w : shellQuote(w));
    return line;
}

/// Starts the desktop's browser on @a url where there is one; warns otherwise.
void openBrowser(const std::string& url) {
    const char* argv[] = {"xdg-open", url.c_str(), nullptr};
    pid_t pid;
    if (posix_spawnp(&pid, "xdg-open", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) {
        std::cerr << "scanvdb: warning: --open: no xdg-open here; open the URL yourself\n";
        return;
    }
    // Reap it in the background; it returns once the browser has been handed the URL.
    std::thread([pid] {
        int status;
        waitpid(pid, &status, 0);
    }).detach();
}

void runView(const ViewOptions& o) {
    // Ctrl-C and SIGTERM are taken by one thread with sigwait: blocked here, before any worker
    // thread exists, so every thread inherits the mask and none is killed mid-request.
    sigset_t stopSignals;
    sigemptyset(&stopSignals);
    sigaddset(&stopSignals, SIGINT);
    sigaddset(&stopSignals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stopSignals, nullptr);
    std::signal(SIGPIPE, SIG_IGN); // a browser that goes away mid-frame is not an error

    if (!o.window.empty())
        render::parseWindow(o.window); // a bad window fails before the scan is read
    const store::FloatGridRead read = loadGrid(o);
    const openvdb::FloatGrid::Ptr grid = read.grid;
    const std::string source = o.inputs[0];
    if (grid->empty() || grid->activeVoxelCount() == 0)
        throw Error(source, "grid '" + grid->getName() + "' is empty: nothing to view");
    std::unique_ptr<view::ViewSession> session;
    try {
        session = std::make_unique<view::ViewSession>(grid, 2, o.window, read.range);
    } catch (const Error& e) {
        throw Error(source, e.what());
    }

    view::ServerOptions so;
    so.host = o.host;
    so.port = o.port;
    const std::string gridName = grid->getName();
    view::Server server(*session, so,
                        [&o, gridName](const view::FrameRequest& r, const view::FrameSetup& f) {
                            return commandLine(o, gridName, r, f);
                        });
    if (o.host != "127.0.0.1")
        std::cerr << "scanvdb: warning: listening on " << o.host
                  << ", not only on this machine: anyone who can reach it and sees the token "
                     "can view the volume\n";
    std::cout << "scanvdb view: " << server.url() << std::endl;
    if (o.open)
        openBrowser(server.url());

    std::atomic<bool> done{false};
    std::thread signals([&] {
        const timespec tick{0, 200 * 1000 * 1000};
        while (!done) {
            if (sigtimedwait(&stopSignals, nullptr, &tick) > 0) {
                server.stop();
                return;
            }
        }
    });
    server.run();
    done = true;
    signals.join();
}

} // namespace

void addViewCommand(CLI::App& app) {
    auto opt = std::make_shared<ViewOptions>();
    CLI::App* cmd = app.add_subcommand(
        "view", "Explore a grid or a scan in the browser: iso-value, modes, slices, camera");
    cmd->add_option("input", opt->inputs,
                    "A .vdb file, or any scan convert reads (converted "
                    "in memory with the same options)")
        ->required();
    cmd->add_option("--grid", opt->grid,
                    "Float grid of a .vdb (default: density, else the first "
                    "float grid)");
    addScanInputOptions(*cmd, *opt);
    cmd->add_option("--window", opt->window,
                    "Window of the slice, xray and mip modes: LEVEL,WIDTH in the data's units, "
                    "or bone, soft, lung, brain (the page can change it)");
    cmd->add_option("--host", opt->host, "Address to listen on (other than 127.0.0.1: a warning)")
        ->capture_default_str();
    cmd->add_option("--port", opt->port, "Port (default: a free one, printed)")
        ->check(CLI::Range(1, 65535));
    cmd->add_flag("--open", opt->open, "Start the desktop's browser on the page");
    cmd->footer("Prints the page's URL (with its access token) and serves until Ctrl-C.\n"
                "Examples:\n"
                "  scanvdb view head.vdb\n"
                "  scanvdb view ct-series/ --window bone\n"
                "  scanvdb view skull.png --tile 256x256 --slices 100\n"
                "  ssh -L 8080:127.0.0.1:8080 HOST scanvdb view head.vdb --port 8080");
    cmd->callback([opt] { runView(*opt); });
}

} // namespace scanvdb::cli
