#include "rovbench/web/server.h"

#include <fmt/format.h>

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>.
#include <utility>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "rovbench/common/errors.h"

namespace rovbench::web {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

using Clock = std::chrono::steady_clock;

// A slow page must not hold the simulator back: beyond this many queued messages a client loses
// its oldest unsent ones (states are superseded by the next anyway).
constexpr std::size_t kMaxQueuedMessages = 16;
// An HTTP request is at most 16 kB of header and 16 kB of body; the read buffer may hold a little
// more (the start of a pipelined request), but no more than this, so a connection's memory is bounded.
constexpr std::size_t kHttpFieldLimit = 16 * 1024;
constexpr std::size_t kHttpBufferLimit = 3 * kHttpFieldLimit;

struct Asset {
  std::string content_type;
  // Shared with the answers being written, so that many connections fetching the page's largest
  // bundle hold one copy of it, not one each.
  std::shared_ptr<const std::string> body;
};

// Clamped so that a huge timeout (an option of 1e300 s, meaning "never") does not overflow the clock.
std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::min(s, 1e9)));
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::map<std::string, Asset> LoadAssets(const std::string& web_dir) {
  namespace fs = std::filesystem;
  std::map<std::string, Asset> assets;
  if (web_dir.empty()) return assets;
  std::error_code ec;
  if (!fs::is_regular_file(fs::path(web_dir) / "index.html", ec)) {
    throw RunError(
        fmt::format("{}: the viewer's page is not built (no index.html there); build it with "
                    "`make build` (needs npm), or point ROVBENCH_WEB_DIR at a built page",
                    web_dir));
  }
  for (auto it = fs::recursive_directory_iterator(web_dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    std::ifstream in(it->path(), std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    if (!in && !in.eof()) throw InputError(fmt::format("{}: cannot read", it->path().string()));
    const std::string key = "/" + fs::relative(it->path(), web_dir).generic_string();
    assets[key] = Asset{ContentTypeFor(key), std::make_shared<const std::string>(body.str())};
  }
  if (ec) throw InputError(fmt::format("{}: cannot list the viewer's page: {}", web_dir, ec.message()));
  return assets;
}

}  // namespace

std::string ContentTypeFor(const std::string& path) {
  static const std::map<std::string, std::string> kTypes = {{".html", "text/html; charset=utf-8"},
                                                            {".js", "text/javascript; charset=utf-8"},
                                                            {".mjs", "text/javascript; charset=utf-8"},
                                                            {".css", "text/css; charset=utf-8"},
                                                            {".json", "application/json"},
                                                            {".svg", "image/svg+xml"},
                                                            {".png", "image/png"},
                                                            {".ico", "image/x-icon"},
                                                            {".map", "application/json"},
                                                            {".woff2", "font/woff2"},
                                                            {".txt", "text/plain; charset=utf-8"}};
  const auto dot = path.rfind('.');
  if (dot != std::string::npos) {
    const auto it = kTypes.find(path.substr(dot));
    if (it != kTypes.end()) return it->second;
  }
  return "application/octet-stream";
}

std::optional<std::string> SafeRequestPath(const std::string& target) {
  if (target.empty() || target[0] != '/') return std::nullopt;
  const std::string raw = target.substr(0, target.find_first_of("?#"));
  std::string path;
  path.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] != '%') {
      path += raw[i];
      continue;
    }
    if (i + 2 >= raw.size()) return std::nullopt;
    const int hi = HexDigit(raw[i + 1]), lo = HexDigit(raw[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    path += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  if (path.find('\\') != std::string::npos || path.find('\0') != std::string::npos) return std::nullopt;
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string_view segment(path.data() + start, end - start);
    if (segment == ".." || segment == ".") return std::nullopt;
    start = end + 1;
  }
  return path;
}

class WsSession;

class Session {
 public:
  virtual ~Session() = default;
  virtual void Close() = 0;
};

struct Server::Impl {
  ServerOptions options;
  asio::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  asio::steady_timer accept_retry{ioc};
  int port = 0;
  std::string policy;   // Content-Security-Policy, which names the port
  std::string refusal;  // the whole answer to a connection past max_connections
  std::map<std::string, Asset> assets;
  std::map<std::string, std::function<HttpResponse()>> routes;
  MessageHandler on_message;
  std::function<std::string()> hello;
  // Touched on the server thread only.
  std::set<std::shared_ptr<Session>> sessions;
  std::set<WsSession*> websockets;
  std::atomic<std::size_t> client_count{0};
  std::atomic<std::size_t> connection_count{0};
  std::atomic<bool> stopping{false};
  std::thread thread;
  std::mutex wait_mutex;
  std::condition_variable wait_cv;
  bool stop_requested = false;
  bool started = false;
  std::unique_ptr<asio::signal_set> signals;

  static std::string_view View(beast::string_view s) { return {s.data(), s.size()}; }
  bool HostAllowed(std::string_view host) const {
    return host == fmt::format("127.0.0.1:{}", port) || host == fmt::format("localhost:{}", port);
  }
  bool OriginAllowed(std::string_view origin) const {
    return origin.empty() || origin == fmt::format("http://127.0.0.1:{}", port) ||
           origin == fmt::format("http://localhost:{}", port);
  }
  // The headers of every answer, refusals and the WebSocket handshake's included.
  template <class Message>
  void SetCommonHeaders(Message& res) const {
    res.set(http::field::server, "rovbench");
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("Referrer-Policy", "no-referrer");
    res.set("Content-Security-Policy", policy);
  }
  void Add(std::shared_ptr<Session> session) {
    sessions.insert(std::move(session));
    connection_count = sessions.size();
  }
  void Remove(const std::shared_ptr<Session>& session) {
    sessions.erase(session);
    connection_count = sessions.size();
  }
  void RequestStop() {
    {
      std::lock_guard lock(wait_mutex);
      stop_requested = true;
    }
    wait_cv.notify_all();
  }
  void DoAccept();
  void Refuse(tcp::socket socket) const;
};

class WsSession : public Session, public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, Server::Impl* server)
      : ws_(std::move(socket)),
        server_(server),
        send_timer_(server->ioc),
        burst_(std::max(1.0, server->options.max_messages_per_second)),
        tokens_(burst_),
        refilled_(Clock::now()) {}

  void Run(http::request<http::string_body> request) {
    // Beast's suggested server timeouts, but the opening and closing handshakes within
    // request_timeout_s rather than 30 s: after a protocol error the server sends its close frame and
    // waits for the client's, which a client that stopped sending never sends (found by the
    // server_ws fuzz target, whose client then waited 30 s for the connection to end).
    auto timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.handshake_timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        Seconds(server_->options.request_timeout_s));
    ws_.set_option(timeouts);
    ws_.set_option(websocket::stream_base::decorator(
        [server = server_](websocket::response_type& res) { server->SetCommonHeaders(res); }));
    ws_.read_message_max(server_->options.max_message_bytes);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) { self->OnAccept(ec); });
  }

  void Send(std::shared_ptr<const std::string> message) {
    if (finished_) return;
    if (queue_.size() >= kMaxQueuedMessages) queue_.erase(queue_.begin() + 1);  // front is being written
    queue_.push_back(std::move(message));
    if (queue_.size() == 1) DoWrite();
  }

  void Close() override {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
    // A pending send timer would keep the session, and at Stop the server thread, alive until it fired.
    send_timer_.cancel();
  }

 private:
  void OnAccept(beast::error_code ec) {
    if (ec || server_->stopping) return Finish();
    server_->websockets.insert(this);
    server_->client_count = server_->websockets.size();
    if (server_->hello) Send(std::make_shared<const std::string>(server_->hello()));
    DoRead();
  }
  void DoRead() {
    ws_.async_read(buffer_,
                   [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
  }
  // A token bucket: max_messages_per_second tokens a second, holding at most a second's worth, so
  // a page's bursts (a key pressed with the repeat due) pass while a flood is cut to the rate.
  bool Admit(Clock::time_point now) {
    const double rate = server_->options.max_messages_per_second;
    tokens_ = std::min(burst_, tokens_ + rate * std::chrono::duration<double>(now - refilled_).count());
    refilled_ = now;
    if (tokens_ < 1.0) return false;
    tokens_ -= 1.0;
    return true;
  }
  void OnRead(beast::error_code ec) {
    if (ec) return Finish();
    const Clock::time_point now = Clock::now();
    std::optional<std::string> reply;
    if (!Admit(now)) {
      // Dropped unread. One notice a second at most, so that a flood does not become a flood of
      // replies (which the flooder, not reading, would leave queued anyway).
      if (!told_ || now - told_at_ >= std::chrono::seconds(1)) {
        reply = fmt::format(
            R"({{"type":"error","message":"too many messages: more than {:g} a second; the excess is dropped"}})",
            server_->options.max_messages_per_second);
        told_ = true;
        told_at_ = now;
      }
    } else if (!ws_.got_text()) {
      reply = R"({"type":"error","message":"binary messages are not understood; send JSON text"})";
    } else if (server_->on_message) {
      reply = server_->on_message(beast::buffers_to_string(buffer_.data()));
    }
    buffer_.consume(buffer_.size());
    if (reply) Send(std::make_shared<const std::string>(std::move(*reply)));
    DoRead();
  }
  void DoWrite() {
    ws_.text(true);
    const std::uint64_t write = ++writes_;
    send_timer_.expires_after(Seconds(server_->options.send_timeout_s));
    send_timer_.async_wait([self = shared_from_this(), write](beast::error_code ec) {
      // The same write still pending: the client has not taken one message in send_timeout_s.
      if (!ec && write == self->writes_ && !self->queue_.empty()) self->Finish();
    });
    ws_.async_write(asio::buffer(*queue_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnWrite(ec); });
  }
  void OnWrite(beast::error_code ec) {
    if (ec) return Finish();
    queue_.pop_front();
    if (!queue_.empty()) return DoWrite();
    send_timer_.cancel();
  }
  void Finish() {
    if (finished_) return;  // both a read and a write may fail on the same close
    finished_ = true;
    Close();
    server_->websockets.erase(this);
    server_->client_count = server_->websockets.size();
    server_->Remove(shared_from_this());
  }

  websocket::stream<beast::tcp_stream> ws_;
  Server::Impl* server_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  asio::steady_timer send_timer_;
  std::uint64_t writes_ = 0;
  bool finished_ = false;
  const double burst_;
  double tokens_;
  Clock::time_point refilled_;
  bool told_ = false;
  Clock::time_point told_at_{};
};

class HttpSession : public Session, public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, Server::Impl* server) : stream_(std::move(socket)), server_(server) {}

  void Run() { DoRead(); }
  void Close() override {
    beast::error_code ignored;
    stream_.socket().close(ignored);
  }

 private:
  void DoRead() {
    if (server_->stopping) return Finish();
    parser_.emplace();
    parser_->header_limit(kHttpFieldLimit);
    parser_->body_limit(kHttpFieldLimit);
    // Counted from here, so an idle keep-alive connection and one that trickles its request in (or
    // never finishes it) are closed alike.
    stream_.expires_after(Seconds(server_->options.request_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
  }

  void OnRead(beast::error_code ec) {
    if (ec) return Finish();
    http::request<http::string_body> req = parser_->release();
    if (websocket::is_upgrade(req)) return Upgrade(std::move(req));
    HttpResponse r = Answer(req);
    const auto body = r.shared_body ? r.shared_body : std::make_shared<const std::string>(std::move(r.body));
    // The answer points into `body`, which the write's handler keeps alive: an asset or a route's
    // shared answer is sent without a copy per connection.
    auto res = std::make_shared<http::response<http::span_body<const char>>>(
        static_cast<http::status>(r.status), req.version());
    server_->SetCommonHeaders(*res);
    res->set(http::field::content_type, r.content_type);
    res->keep_alive(req.keep_alive());
    if (req.method() != http::verb::head) res->body() = {body->data(), body->size()};
    res->prepare_payload();
    if (req.method() == http::verb::head) res->content_length(body->size());
    stream_.expires_after(Seconds(server_->options.request_timeout_s));
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res, body](beast::error_code wec, std::size_t) {
                        if (wec || !res->keep_alive()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return self->Finish();
                        }
                        self->DoRead();
                      });
  }

  HttpResponse Answer(const http::request<http::string_body>& req) const {
    const auto text = [](int status, std::string body) {
      return HttpResponse{status, "text/plain; charset=utf-8", std::move(body) + "\n"};
    };
    if (!server_->HostAllowed(Server::Impl::View(req[http::field::host])))
      return text(403, "forbidden: unexpected Host header");
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      return text(405, "method not allowed");
    }
    const std::optional<std::string> path = SafeRequestPath(std::string(req.target()));
    if (!path) return text(404, "not found");
    if (const auto route = server_->routes.find(*path); route != server_->routes.end()) {
      try {
        return route->second();
      } catch (const std::exception& e) {
        return text(500, fmt::format("internal error: {}", e.what()));
      }
    }
    const auto asset = server_->assets.find(*path == "/" ? std::string("/index.html") : *path);
    if (asset == server_->assets.end()) return text(404, "not found");
    return HttpResponse{200, asset->second.content_type, "", asset->second.body};
  }

  void Upgrade(http::request<http::string_body> req) {
    int status = 0;
    std::string why;
    const std::optional<std::string> path = SafeRequestPath(std::string(req.target()));
    if (!server_->HostAllowed(Server::Impl::View(req[http::field::host]))) {
      status = 403, why = "unexpected Host header";
    } else if (!server_->OriginAllowed(Server::Impl::View(req[http::field::origin]))) {
      status = 403, why = "WebSocket connections are accepted from this server's own page only";
    } else if (!path || *path != "/ws" || !server_->on_message) {
      status = 404, why = "not found";
    } else if (server_->websockets.size() >= server_->options.max_clients) {
      status = 503, why = "too many viewers";
    }
    if (status != 0) {
      auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(status),
                                                                     req.version());
      server_->SetCommonHeaders(*res);
      res->set(http::field::content_type, "text/plain; charset=utf-8");
      res->body() = why + "\n";
      res->keep_alive(false);
      res->prepare_payload();
      http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        self->Finish();
      });
      return;
    }
    stream_.expires_never();  // the WebSocket stream keeps its own timeouts
    auto ws = std::make_shared<WsSession>(stream_.release_socket(), server_);
    server_->Add(ws);
    ws->Run(std::move(req));
    Finish();
  }

  void Finish() { server_->Remove(shared_from_this()); }

  beast::tcp_stream stream_;
  Server::Impl* server_;
  beast::flat_buffer buffer_{kHttpBufferLimit};
  std::optional<http::request_parser<http::string_body>> parser_;
};

// Past max_connections a connection costs nothing beyond this call: the answer goes out in one
// non-blocking write (a fresh socket's buffer takes it whole) and the socket is closed, nothing read.
// A client that had already sent its request may see a reset instead of the 503.
void Server::Impl::Refuse(tcp::socket socket) const {
  beast::error_code ignored;
  socket.non_blocking(true, ignored);
  socket.write_some(asio::buffer(refusal), ignored);
  socket.shutdown(tcp::socket::shutdown_send, ignored);
  socket.close(ignored);
}

void Server::Impl::DoAccept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (ec) {
      // Out of file descriptors, say: accepting again at once would spin, and the pending
      // connection stays in the backlog until then.
      accept_retry.expires_after(std::chrono::milliseconds(100));
      accept_retry.async_wait([this](beast::error_code wec) {
        if (!wec && !stopping) DoAccept();
      });
      return;
    }
    if (sessions.size() >= options.max_connections) {
      Refuse(std::move(socket));
    } else {
      // States are small and timely: without this, Nagle's algorithm holds one back behind the
      // client's delayed acknowledgement of the last (up to 40 ms on Linux).
      beast::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      auto session = std::make_shared<HttpSession>(std::move(socket), this);
      Add(session);
      session->Run();
    }
    DoAccept();
  });
}

Server::Server(const ServerOptions& options) : impl_(std::make_shared<Impl>()) {
  if (options.port < 0 || options.port > 65535) {
    throw InputError(
        fmt::format("--port: {} is not a TCP port (0 to 65535; 0 picks a free one)", options.port));
  }
  if (options.max_connections == 0) throw InputError("server option max_connections: must be at least 1");
  for (const auto& [name, value] : {std::pair{"request_timeout_s", options.request_timeout_s},
                                    std::pair{"max_messages_per_second", options.max_messages_per_second},
                                    std::pair{"send_timeout_s", options.send_timeout_s}}) {
    if (!(value > 0.0) || !std::isfinite(value))
      throw InputError(fmt::format("server option {}: {} must be positive and finite", name, value));
  }
  impl_->options = options;
  impl_->assets = LoadAssets(options.web_dir);
  const tcp::endpoint endpoint(asio::ip::make_address("127.0.0.1"),
                               static_cast<unsigned short>(options.port));
  beast::error_code ec;
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw RunError(fmt::format("cannot listen on 127.0.0.1:{}: {}", options.port, ec.message()));
  impl_->port = impl_->acceptor.local_endpoint().port();
  impl_->policy = fmt::format(
      "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: "
      "blob:; connect-src 'self' ws://127.0.0.1:{0} ws://localhost:{0}; object-src 'none'; base-uri "
      "'none'; frame-ancestors 'none'",
      impl_->port);
  http::response<http::string_body> refusal{http::status::service_unavailable, 11};
  impl_->SetCommonHeaders(refusal);
  refusal.set(http::field::content_type, "text/plain; charset=utf-8");
  refusal.body() = "too many connections\n";
  refusal.keep_alive(false);
  refusal.prepare_payload();
  std::ostringstream text;
  text << refusal;
  impl_->refusal = text.str();
}

Server::~Server() { Stop(); }

void Server::AddRoute(const std::string& path, std::function<HttpResponse()> handler) {
  impl_->routes[path] = std::move(handler);
}

void Server::EnableWebSocket(MessageHandler on_message, std::function<std::string()> hello) {
  impl_->on_message = std::move(on_message);
  impl_->hello = std::move(hello);
}

void Server::Start() {
  if (impl_->started) return;
  impl_->started = true;
  impl_->DoAccept();
  impl_->thread = std::thread([impl = impl_.get()] { impl->ioc.run(); });
}

void Server::Broadcast(std::string text) {
  if (impl_->stopping) return;
  auto message = std::make_shared<const std::string>(std::move(text));
  asio::post(impl_->ioc, [impl = impl_.get(), message] {
    for (WsSession* ws : impl->websockets) ws->Send(message);
  });
}

void Server::Wait(bool handle_signals) {
  if (handle_signals) {
    impl_->signals = std::make_unique<asio::signal_set>(impl_->ioc, SIGINT, SIGTERM);
    impl_->signals->async_wait([impl = impl_.get()](beast::error_code ec, int) {
      if (!ec) impl->RequestStop();
    });
  }
  std::unique_lock lock(impl_->wait_mutex);
  impl_->wait_cv.wait(lock, [&] { return impl_->stop_requested; });
}

void Server::Interrupt() { impl_->RequestStop(); }

void Server::Stop() {
  if (!impl_ || impl_->stopping.exchange(true)) return;
  impl_->RequestStop();
  if (impl_->started) {
    // Closing every socket on the server thread completes each pending operation with an error;
    // no handler starts a new one once `stopping` is set, so run() returns when they are done.
    asio::post(impl_->ioc, [impl = impl_.get()] {
      beast::error_code ignored;
      impl->acceptor.close(ignored);
      impl->accept_retry.cancel();
      if (impl->signals) impl->signals->cancel(ignored);
      const auto sessions = impl->sessions;
      for (const auto& s : sessions) s->Close();
    });
    impl_->thread.join();
  }
}

int Server::port() const { return impl_->port; }
std::string Server::url() const { return fmt::format("http://127.0.0.1:{}/", impl_->port); }
std::size_t Server::clients() const { return impl_->client_count; }
std::size_t Server::connections() const { return impl_->connection_count; }

}  // namespace rovbench::web
