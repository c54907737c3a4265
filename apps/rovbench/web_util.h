// What `rovbench view` and `rovbench live` share: where the built page is, and serving it until
// Ctrl-C.
#pragma once

#include <string>

#include "rovbench/web/server.h"

namespace rovbench::cli {

/// The built viewer page: $ROVBENCH_WEB_DIR when set, else the build tree's copy.
std::string WebDir();

/// /api/session's JSON.
std::string SessionJson(const std::string& mode, const std::string& title);

/// Prints "rovbench: serving URL (Ctrl-C to stop)" and flushes, so that a script can read the URL.
void AnnounceUrl(const web::Server& server);

}  // namespace rovbench::cli
