#include "web_util.h"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

namespace rovbench::cli {

std::string WebDir() {
  if (const char* dir = std::getenv("ROVBENCH_WEB_DIR"); dir != nullptr && *dir != '\0') return dir;
  return ROVBENCH_WEB_DIR_DEFAULT;
}

std::string SessionJson(const std::string& mode, const std::string& title) {
  return nlohmann::json{{"mode", mode}, {"title", title}, {"version", "0.1.0"}}.dump();
}

void AnnounceUrl(const web::Server& server) {
  fmt::print("rovbench: serving {} (Ctrl-C to stop)\n", server.url());
  std::fflush(stdout);
}

}  // namespace rovbench::cli
