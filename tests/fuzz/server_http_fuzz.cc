// The viewer's and live server's HTTP side (web/server.h) over a real loopback connection: the input is
// sent as the raw bytes of a connection ("@PORT@" becoming the port), the client closes its side, and
// the server must answer and close within 5 s whatever it got, and go on serving. The raw bytes reach
// Boost.Beast's parser, the server's checks of host, origin, method and path, and, after an upgrade,
// its WebSocket framing.
#include "loopback_client.h"
#include "server_fixture.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  rovbench::fuzz::Fixture();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovbench::fuzz;
  const int port = Fixture().server->port();
  {
    LoopbackClient client(port);
    client.Send(WithPort(std::string(reinterpret_cast<const char*>(data), size), port));
    client.ShutdownWrite();
    client.ReadUntil();
  }
  // Whatever the input did, a well-formed request is still answered.
  LoopbackClient probe(port);
  probe.Send(
      WithPort("GET /api/session HTTP/1.1\r\nHost: 127.0.0.1:@PORT@\r\nConnection: close\r\n\r\n", port));
  const std::string answer = probe.ReadUntil();
  if (answer.rfind("HTTP/1.1 200", 0) != 0) Finding("the server stopped answering", answer.substr(0, 200));
  return 0;
}
