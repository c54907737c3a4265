// The viewer's HTTP and WebSocket server (Boost.Beast on one Boost.Asio thread).
//
// It exists to show one page to the user on their own machine, so it is deliberately narrow:
// - it binds 127.0.0.1 only;
// - it serves the files of the built page (read into memory at start) and the routes its owner
//   registers, nothing else: a path that is not one of those, a path with a ".." segment, a
//   backslash or a NUL (also percent-encoded) gets 404, a method other than GET/HEAD gets 405;
// - a Host header other than 127.0.0.1:PORT or localhost:PORT gets 403 (DNS rebinding);
// - a WebSocket upgrade is accepted on /ws only, and only from a page of this server: an Origin
//   header other than http://127.0.0.1:PORT or http://localhost:PORT gets 403. A client that sends
//   no Origin is not a browser, and a local program could forge any Origin anyway, so it is let in.
//
// It stays bounded under load (docs/viewer.md, "Limits"): at most max_connections TCP connections
// (more get 503 and are closed at once), a request that is not complete within request_timeout_s
// closes its connection, a WebSocket client sending more than max_messages_per_second has the
// excess dropped, and one that reads nothing for send_timeout_s while a message waits is dropped.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace rovbench::web {

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  /// Sent instead of `body` when set: a large answer kept by its route (a run's JSON) is then shared
  /// by every connection sending it instead of copied for each.
  std::shared_ptr<const std::string> shared_body = nullptr;
};

struct ServerOptions {
  int port = 0;         ///< TCP port on 127.0.0.1; 0 picks a free one
  std::string web_dir;  ///< the built page: index.html and its assets (empty: API routes only)
  std::size_t max_message_bytes = 64 * 1024;  ///< largest WebSocket message; a bigger one closes the client
  std::size_t max_clients = 32;               ///< WebSocket clients at once; more get 503
  /// TCP connections at once, HTTP and WebSocket together. A connection past it is answered 503 and
  /// closed at once, before anything is read from it. A page takes about 7 (6 HTTP, 1 WebSocket).
  std::size_t max_connections = 256;
  /// A request must arrive whole within this [s], counted from when the server starts waiting for it
  /// (so it also bounds an idle keep-alive connection), and an answer must be written within it;
  /// otherwise the connection is closed.
  double request_timeout_s = 10.0;
  /// WebSocket messages a client may send per second, with bursts of as many. The excess is dropped
  /// (never given to the handler), and the client is told so by an error message, at most one a second.
  double max_messages_per_second = 200.0;
  /// A WebSocket client that takes longer than this [s] to accept one message (it reads nothing and
  /// its socket's buffers are full) is dropped. Until then it loses its oldest queued messages.
  double send_timeout_s = 10.0;
};

class Server {
 public:
  /// Called on the server thread for each text message from a WebSocket client; a returned
  /// string is sent back to that client only (an error reply, say).
  using MessageHandler = std::function<std::optional<std::string>(const std::string& text)>;

  /// Binds the port and loads the page. Throws InputError when web_dir cannot be read or an option is
  /// out of range (max_connections 0, a timeout or rate that is not positive and finite), RunError when
  /// web_dir has no index.html or the port cannot be bound.
  explicit Server(const ServerOptions& options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// A GET route answered by `handler` (called on the server thread). Register before Start.
  void AddRoute(const std::string& path, std::function<HttpResponse()> handler);
  /// Enables /ws. `hello` makes the first message each new client receives.
  void EnableWebSocket(MessageHandler on_message, std::function<std::string()> hello);

  void Start();
  /// Sends `text` to every WebSocket client. Thread-safe. A client that falls behind by more than
  /// a few messages loses its oldest ones rather than stalling the others.
  void Broadcast(std::string text);
  /// Blocks until Interrupt(), Stop() or, when `handle_signals`, SIGINT or SIGTERM.
  void Wait(bool handle_signals);
  /// Makes Wait return (from any thread); the server keeps serving until Stop().
  void Interrupt();
  /// Closes every connection and joins the server thread. Idempotent; the destructor calls it.
  void Stop();

  int port() const;
  std::string url() const;          ///< http://127.0.0.1:PORT/
  std::size_t clients() const;      ///< WebSocket clients now
  std::size_t connections() const;  ///< TCP connections held now (HTTP and WebSocket)

  /// The impl is shared with the sessions on the server thread; public only so that they can
  /// name it.
  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

/// Content type by file extension (html, js, css, json, svg, png, ico, map, woff2, txt).
std::string ContentTypeFor(const std::string& path);

/// Percent-decodes `target`'s path (query dropped). Returns nothing for a path the server must not
/// look up: not starting with '/', a bad escape, a ".." segment, a backslash or a NUL.
std::optional<std::string> SafeRequestPath(const std::string& target);

}  // namespace rovbench::web
