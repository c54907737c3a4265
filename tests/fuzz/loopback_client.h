// The server fuzz targets' side of the connection: one blocking loopback socket with timeouts, so that
// a server that stops answering is a finding rather than a hung fuzzer.
#pragma once

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <string_view>

#include "fuzz_util.h"

namespace rovbench::fuzz {

class LoopbackClient {
 public:
  explicit LoopbackClient(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    if (fd_ < 0) Finding("socket", std::to_string(errno));
    const timeval timeout{5, 0};  // far above any answer's time and the fixture's own timeouts (1 s)
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    ::setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
      Finding("connect to the server", std::to_string(errno));
  }
  ~LoopbackClient() { ::close(fd_); }
  LoopbackClient(const LoopbackClient&) = delete;
  LoopbackClient& operator=(const LoopbackClient&) = delete;

  /// Sends everything; false when the server closed first (it may, having refused the request).
  bool Send(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t k = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (k <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(k));
    }
    return true;
  }
  /// Reads until `stop` is in what was read, or the server closes; a silence of 5 s is a finding.
  std::string ReadUntil(std::string_view stop = {}) {
    std::string got;
    char buf[4096];
    for (;;) {
      if (!stop.empty() && got.find(stop) != std::string::npos) return got;
      const ssize_t k = ::recv(fd_, buf, sizeof buf, 0);
      if (k == 0) return got;
      if (k < 0) {
        if (errno == ECONNRESET) return got;
        Finding("the server neither answered nor closed within 5 s", got.substr(0, 200));
      }
      got.append(buf, static_cast<std::size_t>(k));
    }
  }
  void ShutdownWrite() { ::shutdown(fd_, SHUT_WR); }

 private:
  int fd_;
};

/// `text` with every "@PORT@" replaced by `port`: the Host and Origin headers the server accepts name
/// its port, which is picked at start, so the corpus and the dictionary spell it this way.
inline std::string WithPort(std::string text, int port) {
  const std::string p = std::to_string(port);
  for (std::size_t at = text.find("@PORT@"); at != std::string::npos; at = text.find("@PORT@", at + p.size()))
    text.replace(at, 6, p);
  return text;
}

}  // namespace rovbench::fuzz
