# Controllers from outside the library: commands speaking the exec protocol over stdin/stdout
# (docs/exec-protocol.md) and C++ plugins loaded with dlopen (docs/plugins.md).
add_rovbench_layer(bridge
  SOURCES exec_controller.cc exec_protocol.cc process.cc plugin.cc
  PUBLIC rovbench::control
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
