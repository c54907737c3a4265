// Loopback HTTP and WebSocket clients for the server's tests (tests/web, tests/cli). Every operation
// runs for at most a given time (5 s unless told), so a server that stops answering fails a test
// instead of hanging it: past the time the socket is closed and the result is asio::error::timed_out.
#pragma once

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>.
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <optional>
#include <string>

namespace rovbench::web::loopback {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

constexpr std::chrono::seconds kIoLimit{5};

/// Runs the asynchronous operation that `start` begins (it is given the completion handler) on
/// `ioc` until it completes or `limit` passes; then closes `socket` and returns timed_out.
template <class Socket, class Start>
beast::error_code RunFor(asio::io_context& ioc, Socket& socket, std::chrono::steady_clock::duration limit,
                         Start&& start) {
  std::optional<beast::error_code> result;
  start([&result](beast::error_code ec, auto&&...) { result = ec; });
  ioc.restart();
  ioc.run_for(limit);
  if (result) return *result;
  beast::error_code ignored;
  socket.close(ignored);
  ioc.restart();
  ioc.run();  // the operation completes with operation_aborted
  return asio::error::timed_out;
}

inline tcp::endpoint Loopback(int port) {
  return {asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)};
}

inline void ThrowIf(beast::error_code ec, const char* what) {
  if (ec) throw beast::system_error(ec, what);
}

struct Reply {
  int status = 0;
  std::string body;
  http::response_header<> headers;
  std::string Header(const std::string& name) const { return std::string(headers[name]); }
};

/// One HTTP/1.1 connection, kept alive across requests.
class HttpConnection {
 public:
  explicit HttpConnection(int port) : port_(port), stream_(ioc_) {
    ThrowIf(RunFor(ioc_, stream_.socket(), kIoLimit,
                   [&](auto handler) { stream_.async_connect(Loopback(port), handler); }),
            "connect");
  }

  /// Sends these bytes as they are (a request cut short, say).
  beast::error_code SendRaw(const std::string& bytes) {
    return RunFor(ioc_, stream_.socket(), kIoLimit,
                  [&](auto handler) { asio::async_write(stream_, asio::buffer(bytes), handler); });
  }

  /// `target` is sent as is (no normalisation, unlike a browser); an empty `host` is this server's.
  /// Throws beast::system_error when the request cannot be written or no whole answer comes in time.
  Reply Request(const std::string& target, http::verb verb = http::verb::get, const std::string& host = "") {
    http::request<http::string_body> req{verb, target, 11};
    req.set(http::field::host, host.empty() ? "127.0.0.1:" + std::to_string(port_) : host);
    ThrowIf(RunFor(ioc_, stream_.socket(), kIoLimit,
                   [&](auto handler) { http::async_write(stream_, req, handler); }),
            "write");
    return ReadReply(verb == http::verb::head);
  }

  /// The next answer on the connection (skip_body for the answer to a HEAD or an upgrade).
  Reply ReadReply(bool skip_body = false, std::chrono::steady_clock::duration limit = kIoLimit) {
    Reply r;
    ThrowIf(TryReadReply(r, skip_body, limit), "read");
    return r;
  }
  beast::error_code TryReadReply(Reply& r, bool skip_body = false,
                                 std::chrono::steady_clock::duration limit = kIoLimit) {
    http::response_parser<http::string_body> parser;
    parser.skip(skip_body);
    const beast::error_code ec = RunFor(ioc_, stream_.socket(), limit, [&](auto handler) {
      if (skip_body) {
        http::async_read_header(stream_, buffer_, parser, handler);
      } else {
        http::async_read(stream_, buffer_, parser, handler);
      }
    });
    if (ec) return ec;
    r.status = static_cast<int>(parser.get().result_int());
    r.body = parser.get().body();
    r.headers = parser.get().base();
    return {};
  }

  /// What reading gives within `limit`: end_of_stream (or a reset) when the server closed the
  /// connection, timed_out when it is still open and silent, success when it sent something.
  beast::error_code WaitForClose(std::chrono::steady_clock::duration limit) {
    char byte;
    return RunFor(ioc_, stream_.socket(), limit,
                  [&](auto handler) { stream_.socket().async_read_some(asio::buffer(&byte, 1), handler); });
  }

  void Close() {
    beast::error_code ignored;
    stream_.socket().close(ignored);
  }

 private:
  int port_;
  asio::io_context ioc_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
};

/// One request on a fresh connection.
inline Reply Request(int port, const std::string& target, http::verb verb = http::verb::get,
                     const std::string& host = "") {
  return HttpConnection(port).Request(target, verb, host);
}

/// The answer to a WebSocket upgrade request (101 when the server accepts), headers only. Beast's
/// client does not hand back the answer to a declined handshake, hence plain HTTP.
inline Reply Upgrade(int port, const std::string& origin, const std::string& path = "/ws") {
  HttpConnection c(port);
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                              "\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: "
                              "13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n" +
                              (origin.empty() ? "" : "Origin: " + origin + "\r\n") + "\r\n";
  ThrowIf(c.SendRaw(request), "write");
  return c.ReadReply(/*skip_body=*/true);
}
inline int UpgradeStatus(int port, const std::string& origin, const std::string& path = "/ws") {
  return Upgrade(port, origin, path).status;
}

class WsClient {
 public:
  /// `receive_buffer` > 0 sets the socket's receive buffer (bytes) before connecting: a small one
  /// makes a client that does not read fill up quickly.
  WsClient(int port, const std::string& origin, int receive_buffer = 0) : ws_(ioc_) {
    tcp::socket& socket = beast::get_lowest_layer(ws_).socket();
    if (receive_buffer > 0) {
      socket.open(tcp::v4());
      socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer));
    }
    ThrowIf(
        RunFor(ioc_, socket, kIoLimit,
               [&](auto handler) { beast::get_lowest_layer(ws_).async_connect(Loopback(port), handler); }),
        "connect");
    ws_.set_option(websocket::stream_base::decorator([origin](websocket::request_type& req) {
      if (!origin.empty()) req.set(http::field::origin, origin);
    }));
    ThrowIf(RunFor(ioc_, socket, kIoLimit,
                   [&](auto handler) {
                     ws_.async_handshake("127.0.0.1:" + std::to_string(port), "/ws", handler);
                   }),
            "handshake");
  }

  /// The next message; throws beast::system_error when the connection fails or closes, or nothing
  /// comes within `limit` (timed_out).
  std::string Read(std::chrono::steady_clock::duration limit = kIoLimit) {
    std::string text;
    ThrowIf(TryRead(text, limit), "read");
    return text;
  }
  beast::error_code TryRead(std::string& text, std::chrono::steady_clock::duration limit = kIoLimit) {
    beast::flat_buffer b;
    const beast::error_code ec = RunFor(ioc_, beast::get_lowest_layer(ws_).socket(), limit,
                                        [&](auto handler) { ws_.async_read(b, handler); });
    text = beast::buffers_to_string(b.data());
    return ec;
  }
  void Write(const std::string& text) {
    ws_.text(true);
    ThrowIf(RunFor(ioc_, beast::get_lowest_layer(ws_).socket(), kIoLimit,
                   [&](auto handler) { ws_.async_write(asio::buffer(text), handler); }),
            "write");
  }
  /// The close frame's reason, once a read has failed with websocket::error::closed.
  websocket::close_reason reason() const { return ws_.reason(); }
  /// Vanishes without a close frame.
  void Drop() {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

 private:
  asio::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
};

}  // namespace rovbench::web::loopback
