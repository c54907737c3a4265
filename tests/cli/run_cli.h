// Runs the rovbench binary under test (ROVBENCH_CLI) as a user runs it, for the CLI tests.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace rovbench::test {

struct CmdResult {
  int status;          ///< exit status, -1 if the process did not exit normally
  std::string output;  ///< what it printed on the streams `redirect` sends to the pipe
};

/// `rovbench ARGS REDIRECT`: "2>&1" captures both streams, "2>/dev/null" standard output only.
inline CmdResult RunCli(const std::string& args, const std::string& redirect = "2>&1") {
  const std::string cmd = std::string(ROVBENCH_CLI) + " " + args + " " + redirect;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

}  // namespace rovbench::test
