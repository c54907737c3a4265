#include "web_util.h"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "rovbench/version.h"

namespace rovbench::cli {

std::string WebDir() {
  if (const char* dir = std::getenv("ROVBENCH_WEB_DIR"); dir != nullptr && *dir != '\0') return dir;
  // An installed rovbench (PREFIX/bin) serves PREFIX/share/rovbench/web; a build tree's, its own.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share/rovbench/web";
    if (std::filesystem::exists(installed / "index.html", ec)) return installed.string();
  }
  return ROVBENCH_WEB_DIR_DEFAULT;
}

std::string SessionJson(const std::string& mode, const std::string& title) {
  return nlohmann::json{{"mode", mode}, {"title", title}, {"version", ROVBENCH_VERSION}}.dump();
}

void AnnounceUrl(const web::Server& server) {
  fmt::print("rovbench: serving {} (Ctrl-C to stop)\n", server.url());
  std::fflush(stdout);
}

}  // namespace rovbench::cli
