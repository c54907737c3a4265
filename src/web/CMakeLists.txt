# The viewer's HTTP/WebSocket server (Boost.Beast, header-only in Debian's libboost-dev) and what it
# sends.
add_rovbench_layer(web
  SOURCES server.cc viewer_data.cc live_protocol.cc
  PUBLIC rovbench::io
  PRIVATE fmt::fmt Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
