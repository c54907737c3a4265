#include "rovbench/web/server.h"

#include <fmt/format.h>

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>.
#include <utility>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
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

// A slow page must not hold the simulator back: beyond this many queued messages a client loses
// its oldest unsent ones (states are superseded by the next anyway).
constexpr std::size_t kMaxQueuedMessages = 16;

struct Asset {
  std::string content_type;
  std::string body;
};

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
    assets[key] = Asset{ContentTypeFor(key), body.str()};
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
  int port = 0;
  std::map<std::string, Asset> assets;
  std::map<std::string, std::function<HttpResponse()>> routes;
  MessageHandler on_message;
  std::function<std::string()> hello;
  // Touched on the server thread only.
  std::set<std::shared_ptr<Session>> sessions;
  std::set<WsSession*> websockets;
  std::atomic<std::size_t> client_count{0};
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
  std::string SecurityPolicy() const {
    return fmt::format(
        "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: "
        "blob:; "
        "connect-src 'self' ws://127.0.0.1:{0} ws://localhost:{0}; object-src 'none'; base-uri 'none'; "
        "frame-ancestors 'none'",
        port);
  }
  void RequestStop() {
    {
      std::lock_guard lock(wait_mutex);
      stop_requested = true;
    }
    wait_cv.notify_all();
  }
  void DoAccept();
};

class WsSession : public Session, public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, Server::Impl* server) : ws_(std::move(socket)), server_(server) {}

  void Run(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "rovbench"); }));
    ws_.read_message_max(server_->options.max_message_bytes);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) { self->OnAccept(ec); });
  }

  void Send(std::shared_ptr<const std::string> message) {
    if (queue_.size() >= kMaxQueuedMessages) queue_.erase(queue_.begin() + 1);  // front is being written
    queue_.push_back(std::move(message));
    if (queue_.size() == 1) DoWrite();
  }

  void Close() override {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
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
  void OnRead(beast::error_code ec) {
    if (ec) return Finish();
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    std::optional<std::string> reply;
    if (!ws_.got_text()) {
      reply = R"({"type":"error","message":"binary messages are not understood; send JSON text"})";
    } else if (server_->on_message) {
      reply = server_->on_message(text);
    }
    if (reply) Send(std::make_shared<const std::string>(std::move(*reply)));
    DoRead();
  }
  void DoWrite() {
    ws_.text(true);
    ws_.async_write(asio::buffer(*queue_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnWrite(ec); });
  }
  void OnWrite(beast::error_code ec) {
    if (ec) return Finish();
    queue_.pop_front();
    if (!queue_.empty()) DoWrite();
  }
  void Finish() {
    Close();
    server_->websockets.erase(this);
    server_->client_count = server_->websockets.size();
    server_->sessions.erase(shared_from_this());
  }

  websocket::stream<beast::tcp_stream> ws_;
  Server::Impl* server_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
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
    parser_->header_limit(16 * 1024);
    parser_->body_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
  }

  void OnRead(beast::error_code ec) {
    if (ec) return Finish();
    http::request<http::string_body> req = parser_->release();
    if (websocket::is_upgrade(req)) return Upgrade(std::move(req));
    HttpResponse r = Answer(req);
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(r.status),
                                                                   req.version());
    res->set(http::field::server, "rovbench");
    res->set(http::field::content_type, r.content_type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->set("Referrer-Policy", "no-referrer");
    res->set("Content-Security-Policy", server_->SecurityPolicy());
    res->keep_alive(req.keep_alive());
    const std::size_t length = r.body.size();
    if (req.method() != http::verb::head) res->body() = std::move(r.body);
    res->prepare_payload();
    if (req.method() == http::verb::head) res->content_length(length);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code wec, std::size_t) {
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
    return HttpResponse{200, asset->second.content_type, asset->second.body};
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
    server_->sessions.insert(ws);
    ws->Run(std::move(req));
    Finish();
  }

  void Finish() { server_->sessions.erase(shared_from_this()); }

  beast::tcp_stream stream_;
  Server::Impl* server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

void Server::Impl::DoAccept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (!ec) {
      auto session = std::make_shared<HttpSession>(std::move(socket), this);
      sessions.insert(session);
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

}  // namespace rovbench::web
