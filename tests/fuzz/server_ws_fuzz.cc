// The live server's WebSocket messages (web/server.h, web/live_protocol.h) over a real loopback
// connection: after a valid handshake, each line of the input is sent as one text message (one
// frame, masked with a zero key as RFC 6455 lets a client do), the replies are read, and the server
// must close within 5 s once the client closes its side.
#include <string_view>

#include "loopback_client.h"
#include "server_fixture.h"

namespace {

std::string TextFrame(std::string_view payload) {
  std::string f;
  f += static_cast<char>(0x81);  // FIN, text
  const std::size_t n = payload.size();
  if (n < 126) {
    f += static_cast<char>(0x80 | n);
  } else if (n < 65536) {
    f += static_cast<char>(0x80 | 126);
    f += static_cast<char>(n >> 8);
    f += static_cast<char>(n & 0xff);
  } else {
    f += static_cast<char>(0x80 | 127);
    for (int shift = 56; shift >= 0; shift -= 8) f += static_cast<char>((n >> shift) & 0xff);
  }
  f.append(4, '\0');  // the masking key: zero leaves the payload as it is
  f.append(payload);
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  rovbench::fuzz::Fixture();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovbench::fuzz;
  const int port = Fixture().server->port();
  LoopbackClient client(port);
  client.Send(
      WithPort("GET /ws HTTP/1.1\r\nHost: 127.0.0.1:@PORT@\r\nOrigin: http://127.0.0.1:@PORT@\r\nUpgrade: "
               "websocket\r\n"
               "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: "
               "13\r\n\r\n",
               port));
  const std::string head = client.ReadUntil("\r\n\r\n");
  if (head.rfind("HTTP/1.1 101", 0) != 0) Finding("the handshake was refused", head.substr(0, 200));
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  std::string frames;
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    frames += TextFrame(rest.substr(0, nl));
    rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
  }
  client.Send(frames);
  client.ShutdownWrite();
  client.ReadUntil();
  return 0;
}
