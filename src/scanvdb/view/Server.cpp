#include <scanvdb/view/Server.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/view/PageAssets.h>
#include <scanvdb/view/ViewSession.h>

#include <httplib.h>

#include <arpa/inet.h>
#include <sys/socket.h>

#include <atomic>
#include <cctype>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <random>
#include <thread>

namespace scanvdb::view {

namespace {

std::string randomToken() {
    std::random_device rd; // the system's entropy source (getrandom / /dev/urandom)
    std::string token;
    char buf[9];
    for (int i = 0; i < 4; ++i) {
        std::snprintf(buf, sizeof(buf), "%08x", static_cast<unsigned>(rd()));
        token += buf;
    }
    return token;
}

/// Compares in time independent of where the strings first differ.
bool sameToken(const std::string& a, const std::string& b) {
    if (a.size() != b.size())
        return false;
    unsigned char diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        diff |= static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

bool isIpLiteral(const std::string& name, int family) {
    unsigned char buf[sizeof(struct in6_addr)];
    return inet_pton(family, name.c_str(), buf) == 1;
}

/// A Host header that names this machine by address: an IP literal or localhost, with any
/// port (an SSH tunnel may forward another local port). A DNS-rebinding page sends its own
/// domain name instead.
bool hostAllowed(const std::string& host) {
    std::string name, port;
    if (!host.empty() && host[0] == '[') {
        const std::size_t close = host.find(']');
        if (close == std::string::npos)
            return false;
        name = host.substr(1, close - 1);
        port = host.substr(close + 1);
        if (!isIpLiteral(name, AF_INET6))
            return false;
    } else {
        const std::size_t colon = host.find(':');
        name = host.substr(0, colon);
        port = colon == std::string::npos ? "" : host.substr(colon);
        if (name != "localhost" && !isIpLiteral(name, AF_INET))
            return false;
    }
    if (port.empty())
        return true;
    if (port.size() < 2 || port.size() > 6 || port[0] != ':')
        return false;
    for (std::size_t i = 1; i < port.size(); ++i)
        if (!std::isdigit(static_cast<unsigned char>(port[i])))
            return false;
    return true;
}

void plain(httplib::Response& res, int status, const std::string& line) {
    res.status = status;
    res.set_content(line + "\n", "text/plain; charset=utf-8");
}

} // namespace

struct Server::Impl {
    ViewSession& session;
    ServerOptions options;
    CommandLineFn commandLine;
    httplib::Server http;
    int port = 0;

    std::mutex mutex;
    std::condition_variable cv;
    bool stopRequested = false;
    std::atomic<bool> listening{false};

    Impl(ViewSession& s, const ServerOptions& o, CommandLineFn c)
        : session(s), options(o), commandLine(std::move(c)) {}

    void routes();
    void frame(const httplib::Request& req, httplib::Response& res);
    void command(const httplib::Request& req, httplib::Response& res);
};

void Server::Impl::routes() {
    const int threads = std::max(1, options.threads);
    http.new_task_queue = [threads] { return new httplib::ThreadPool(std::size_t(threads)); };
    // httplib's default sets SO_REUSEPORT, which lets a second server share a port in use;
    // SO_REUSEADDR alone still allows a quick restart on the same port.
    http.set_socket_options([](socket_t sock) {
        int yes = 1;
        setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    });
    // A response goes out as its headers, then its body. Under Nagle's algorithm a body shorter
    // than a segment waits for the headers' acknowledgement, which the client delays (40 ms on
    // Linux): every JPEG frame of a drag came 40 ms late. Send each write at once.
    http.set_tcp_nodelay(true);
    http.set_payload_max_length(4096);
    // Short keep-alive: an idle browser connection must not hold up a shutdown for long.
    http.set_keep_alive_timeout(2);
    http.set_read_timeout(10, 0);
    http.set_write_timeout(10, 0);
    http.set_default_headers({
        {"Cache-Control", "no-store"},
        {"X-Content-Type-Options", "nosniff"},
        {"X-Frame-Options", "DENY"},
        {"Referrer-Policy", "no-referrer"},
        {"Content-Security-Policy", "default-src 'self'; img-src 'self' blob:; "
                                    "frame-ancestors 'none'"},
    });

    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        if (!hostAllowed(req.get_header_value("Host"))) {
            plain(res, 403, "forbidden: unexpected Host header");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (req.get_param_value_count("token") != 1 ||
            !sameToken(req.get_param_value("token"), options.token)) {
            plain(res, 403, "forbidden: missing or wrong token");
            return httplib::Server::HandlerResponse::Handled;
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });
    http.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "internal error";
            try {
                std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                what += std::string(": ") + e.what();
            } catch (...) {
            }
            plain(res, 500, what);
        });

    auto asset = [this](const std::string& name) {
        return [this, name](const httplib::Request&, httplib::Response& res) {
            const PageAsset* a = findPageAsset(name);
            if (!a)
                return plain(res, 404, "not found");
            std::string body(a->content);
            // The page's own links carry the token (every request needs it).
            for (std::size_t at; (at = body.find("@TOKEN@")) != std::string::npos;)
                body.replace(at, 7, options.token);
            res.set_content(body, std::string(a->mimeType).c_str());
        };
    };
    http.Get("/", asset("index.html"));
    http.Get("/view.js", asset("view.js"));
    http.Get("/view.css", asset("view.css"));
    http.Get("/api/info", [this](const httplib::Request&, httplib::Response& res) {
        res.set_content(session.info(), "application/json");
    });
    http.Get("/api/frame",
             [this](const httplib::Request& q, httplib::Response& r) { frame(q, r); });
    http.Get("/api/command",
             [this](const httplib::Request& q, httplib::Response& r) { command(q, r); });
}

void Server::Impl::frame(const httplib::Request& req, httplib::Response& res) {
    try {
        const FrameRequest request =
            parseFrameRequest(req.params, session.scene(), session.defaultWindow());
        const FrameResult f = session.renderFrame(request);
        res.set_content(reinterpret_cast<const char*>(f.bytes.data()), f.bytes.size(),
                        f.mimeType.c_str());
        const double mrays =
            f.stats.traceSeconds > 0.0 ? double(f.stats.rays) / f.stats.traceSeconds * 1e-6 : 0.0;
        char buf[64];
        auto header = [&](const char* name, const char* fmt, double v) {
            std::snprintf(buf, sizeof(buf), fmt, v);
            res.set_header(name, buf);
        };
        header("X-Render-Ms", "%.2f", f.renderMs);
        header("X-Encode-Ms", "%.2f", f.encodeMs);
        header("X-Mrays", "%.3f", mrays);
        header("X-Rays", "%.0f", double(f.stats.rays));
        header("X-Hits", "%.0f", double(f.stats.hits));
        res.set_header("X-Frame-Size", std::to_string(f.width) + "x" + std::to_string(f.height));
    } catch (const FrameDropped& e) {
        res.status = 204;
    } catch (const FrameBusy& e) {
        plain(res, 503, e.what());
    } catch (const Error& e) {
        plain(res, 400, std::string("bad request: ") + e.what());
    }
}

void Server::Impl::command(const httplib::Request& req, httplib::Response& res) {
    try {
        const FrameRequest request =
            parseFrameRequest(req.params, session.scene(), session.defaultWindow());
        const FrameSetup setup = frameSetup(request, session.scene());
        const std::string line = commandLine ? commandLine(request, setup) : std::string();
        if (line.empty())
            return plain(res, 404, "no command line for this view");
        res.set_content(line + "\n", "text/plain; charset=utf-8");
    } catch (const Error& e) {
        plain(res, 400, std::string("bad request: ") + e.what());
    }
}

Server::Server(ViewSession& session, const ServerOptions& options, CommandLineFn commandLine)
    : mImpl(std::make_unique<Impl>(session, options, std::move(commandLine))) {
    Impl& m = *mImpl;
    if (m.options.token.empty())
        m.options.token = randomToken();
    if (m.options.port < 0 || m.options.port > 65535)
        throw ParameterError("port",
                             "port " + std::to_string(m.options.port) + " is outside 0..65535");
    m.routes();
    const std::string where = m.options.host + ":" + std::to_string(m.options.port);
    if (m.options.port == 0) {
        m.port = m.http.bind_to_any_port(m.options.host);
        if (m.port <= 0)
            throw Error(where, "cannot listen there (bad address?)");
    } else {
        if (!m.http.bind_to_port(m.options.host, m.options.port))
            throw Error(where, "cannot listen there (port in use or bad address)");
        m.port = m.options.port;
    }
}

Server::~Server() {
    stop();
}

int Server::port() const {
    return mImpl->port;
}

const std::string& Server::token() const {
    return mImpl->options.token;
}

std::string Server::url() const {
    const std::string& h = mImpl->options.host;
    const std::string host = h.find(':') != std::string::npos ? "[" + h + "]" : h;
    return "http://" + host + ":" + std::to_string(mImpl->port) + "/?token=" + mImpl->options.token;
}

void Server::run() {
    Impl& m = *mImpl;
    // httplib's stop() only acts once listening has begun; this watcher repeats it until the
    // loop below has returned, so a stop() that comes early is not lost.
    std::thread watcher([&m] {
        std::unique_lock<std::mutex> lock(m.mutex);
        m.cv.wait(lock, [&m] { return m.stopRequested; });
        while (!m.cv.wait_for(lock, std::chrono::milliseconds(20), [&m] { return !m.listening; }))
            m.http.stop();
    });
    {
        std::lock_guard<std::mutex> lock(m.mutex);
        m.listening = !m.stopRequested;
    }
    if (m.listening)
        m.http.listen_after_bind();
    {
        std::lock_guard<std::mutex> lock(m.mutex);
        m.listening = false;
        m.stopRequested = true;
    }
    m.cv.notify_all();
    watcher.join();
}

void Server::stop() {
    {
        std::lock_guard<std::mutex> lock(mImpl->mutex);
        mImpl->stopRequested = true;
    }
    mImpl->cv.notify_all();
    mImpl->http.stop();
}

} // namespace scanvdb::view
