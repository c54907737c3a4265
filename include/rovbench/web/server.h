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
};

struct ServerOptions {
  int port = 0;         ///< TCP port on 127.0.0.1; 0 picks a free one
  std::string web_dir;  ///< the built page: index.html and its assets (empty: API routes only)
  std::size_t max_message_bytes = 64 * 1024;  ///< largest WebSocket message accepted
  std::size_t max_clients = 32;               ///< WebSocket clients at once; more get 503
};

class Server {
 public:
  /// Called on the server thread for each text message from a WebSocket client; a returned
  /// string is sent back to that client only (an error reply, say).
  using MessageHandler = std::function<std::optional<std::string>(const std::string& text)>;

  /// Binds the port and loads the page. Throws InputError when web_dir has no index.html or
  /// cannot be read, RunError when the port cannot be bound.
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
  std::string url() const;  ///< http://127.0.0.1:PORT/
  std::size_t clients() const;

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
