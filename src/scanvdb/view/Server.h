#pragma once

/// @file Server.h
/// @brief The viewer's HTTP server: the embedded page and a small API over one ViewSession.
///
/// Routes (all GET, all need the session token as `token=` in the query):
/// - `/`, `/view.js`, `/view.css`: the page;
/// - `/api/info`: the volume (ViewSession::info());
/// - `/api/frame?...`: one encoded frame (FrameRequest fields); response headers carry the
///   render statistics; 204 when a newer request dropped it, 503 when no render slot freed;
/// - `/api/command?...`: the batch command line that renders the same frame (from the
///   caller's CommandLineFn, since only the caller knows how its input was named).
/// Security: a request without the token gets 403, and so does one whose Host header is not
/// an IP address or `localhost` (a DNS-rebinding page sends its own name). A bad field gets 400
/// with one line naming it. Nothing a request says names a file.

#include <scanvdb/view/FrameRequest.h>

#include <functional>
#include <memory>
#include <string>

namespace scanvdb::view {

class ViewSession;

struct ServerOptions {
    std::string host = "127.0.0.1";
    /// 0: any free port.
    int port = 0;
    /// Empty: a random 128-bit token.
    std::string token;
    /// Connection threads (each serves one request at a time).
    int threads = 8;
};

/// The command line for a frame; empty when there is none.
using CommandLineFn = std::function<std::string(const FrameRequest&, const FrameSetup&)>;

/// @warning run() blocks the calling thread; stop() may be called from any thread, also
/// before run().
class Server {
public:
    /// Binds the socket (so port() is known before run()). Throws scanvdb::Error naming the
    /// address when it cannot listen there.
    Server(ViewSession& session, const ServerOptions& options, CommandLineFn commandLine = {});
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    int port() const;
    const std::string& token() const;
    /// http://HOST:PORT/?token=TOKEN
    std::string url() const;

    /// Serves until stop().
    void run();
    void stop();

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace scanvdb::view
