// The viewer's server under load, and `rovbench live` over a long run: figures, not tests (the tests of
// the same faults are tests/web/server_limits_test.cc; they assert behaviour, never speed).
//
//   server_load load --rovbench build/release/rovbench [--connections 500] [--phase-s 15]
//   server_load soak --rovbench build/release/rovbench [--rate 100] [--duration 3600] [--warmup-s 5]
//
// Both start `rovbench live --port 0` with ROVBENCH_WEB_DIR at a stand-in page (an index.html and a
// 1 MB asset, so that the built page is not needed), and read the server's VmRSS, VmHWM and open file
// descriptors from /proc/PID.
//
// load: a well-behaved client (keep-alive GET /api/session in a loop, and a WebSocket client counting
// states) is measured alone, then while the server also has: N connections (a third send a whole
// request and never read the answer, a third stop mid-request, a third say nothing), a client that
// trickles a request one byte every 0.5 s, a WebSocket flooder sending axes as fast as it can, and a
// WebSocket client that never reads; then again after they have gone. One table row per phase.
//
// soak: one client attached (axes every 100 ms, as the page sends them) for the whole run. After the
// warm-up it records the server's RSS every second, and for every state the simulated time t against
// the wall time w of its arrival: drift(w) = (t - t0) - rate (w - w0), from the first state after the
// warm-up (t0, w0). It prints the RSS growth, the final and largest drift, and the simulated time's
// rate over the run.
//
// Standalone (Boost and POSIX only), built with the project's flags:
//   c++ -std=c++20 -O2 -Wall -Wextra -Wpedantic -Itests benchmarks/server_load.cc -o
//   build/release/server_load -pthread
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "web/web_test_client.h"

namespace {

namespace lb = rovbench::web::loopback;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// `rovbench live ...` in the background; its URL line gives the port.
class Live {
 public:
  Live(const std::string& rovbench, const std::vector<std::string>& args) {
    page_ = std::filesystem::temp_directory_path() / ("server_load_page." + std::to_string(getpid()));
    std::filesystem::create_directories(page_ / "assets");
    std::ofstream(page_ / "index.html") << "<!doctype html><title>stand-in</title>";
    std::ofstream(page_ / "assets" / "big.js") << std::string(1 << 20, 'x');
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      close(out[0]);
      const int null = open("/dev/null", O_WRONLY);
      dup2(null, 2);  // its warnings would interleave with the table
      setenv("ROVBENCH_WEB_DIR", page_.c_str(), 1);
      std::vector<char*> argv = {const_cast<char*>(rovbench.c_str()), const_cast<char*>("live")};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(rovbench.c_str(), argv.data());
      _exit(127);
    }
    close(out[1]);
    std::string output;
    const std::regex url("serving http://127\\.0\\.0\\.1:([0-9]+)/");
    std::smatch m;
    const auto deadline = Clock::now() + 20s;
    while (!std::regex_search(output, m, url) && Clock::now() < deadline) {
      pollfd p{out[0], POLLIN, 0};
      if (poll(&p, 1, 200) <= 0) continue;
      char buf[512];
      const ssize_t n = read(out[0], buf, sizeof buf);
      if (n <= 0) break;
      output.append(buf, static_cast<std::size_t>(n));
    }
    close(out[0]);
    if (!std::regex_search(output, m, url)) throw std::runtime_error("rovbench live gave no URL: " + output);
    port_ = std::stoi(m[1]);
  }
  ~Live() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    std::error_code ignored;
    std::filesystem::remove_all(page_, ignored);
  }
  int port() const { return port_; }
  // The exit status after SIGINT (0 = none sent), or -1 if it has not exited within `limit`.
  int Stop(int sig, std::chrono::seconds limit) {
    if (sig != 0) kill(pid_, sig);
    const auto deadline = Clock::now() + limit;
    while (Clock::now() < deadline) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(10ms);
    }
    return -1;
  }
  // A field of /proc/PID/status in kB (VmRSS, VmHWM).
  double StatusKb(const std::string& field) const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind(field + ":", 0) == 0) return std::stod(line.substr(field.size() + 1));
    }
    return NAN;
  }
  int Fds() const {
    int n = 0;
    std::error_code ec;
    for (auto it = std::filesystem::directory_iterator("/proc/" + std::to_string(pid_) + "/fd", ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
      ++n;
    return n;
  }

 private:
  std::filesystem::path page_;
  pid_t pid_ = -1;
  int port_ = 0;
  bool exited_ = false;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1) + 0.5)))];
}

// A plain blocking socket to 127.0.0.1:port (fd), or -1.
int Connect(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}
void SendAll(int fd, const std::string& s) {
  if (send(fd, s.data(), s.size(), MSG_NOSIGNAL) < 0) {
    // a refused connection may be reset already; what it got is read later
  }
}
// What `fd` has to read within `ms`, and whether the peer closed it.
std::string Drain(int fd, int ms, bool& closed) {
  std::string all;
  closed = false;
  const auto deadline = Clock::now() + std::chrono::milliseconds(ms);
  while (Clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 20) <= 0) continue;
    char buf[4096];
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      closed = true;
      break;
    }
    all.append(buf, static_cast<std::size_t>(n));
  }
  return all;
}

struct Sample {
  std::vector<double> latencies_ms;
  int failures = 0;
  int states = 0;
  double max_state_gap_ms = 0;
};

// The well-behaved pair: HTTP requests on one keep-alive connection (a new one after a failure) and a
// WebSocket client reading states, each in its own thread, recording into the current phase's Sample.
class WellBehaved {
 public:
  explicit WellBehaved(int port) : port_(port) {
    http_ = std::thread([this] { HttpLoop(); });
    ws_ = std::thread([this] { WsLoop(); });
  }
  ~WellBehaved() {
    stop_ = true;
    http_.join();
    ws_.join();
  }
  Sample Take() {
    std::lock_guard lock(mutex_);
    Sample s = std::move(current_);
    current_ = Sample{};
    return s;
  }

 private:
  void HttpLoop() {
    while (!stop_) {
      try {
        lb::HttpConnection c(port_);
        while (!stop_) {
          const auto t0 = Clock::now();
          const lb::Reply r = c.Request("/api/session");
          const double ms = 1e3 * Since(t0);
          std::lock_guard lock(mutex_);
          if (r.status == 200) {
            current_.latencies_ms.push_back(ms);
          } else {
            ++current_.failures;
          }
        }
      } catch (const std::exception&) {
        std::lock_guard lock(mutex_);
        ++current_.failures;
      }
    }
  }
  void WsLoop() {
    while (!stop_) {
      try {
        lb::WsClient ws(port_, "");
        auto last = Clock::now();
        while (!stop_) {
          const std::string m = ws.Read();
          if (m.find(R"("type":"state")") == std::string::npos) continue;
          const auto now = Clock::now();
          std::lock_guard lock(mutex_);
          ++current_.states;
          current_.max_state_gap_ms =
              std::max(current_.max_state_gap_ms, 1e3 * std::chrono::duration<double>(now - last).count());
          last = now;
        }
      } catch (const std::exception&) {
        std::this_thread::sleep_for(100ms);
      }
    }
  }
  int port_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  Sample current_;
  std::thread http_, ws_;
};

struct Row {
  std::string phase;
  double seconds;
  Sample s;
  double rss_mb, hwm_mb;
  int fds;
};

void PrintRow(const Row& r) {
  std::printf(
      "| %-10s | %9.0f | %9.3f | %9.3f | %9.3f | %8d | %8.1f | %10.0f | %7.1f | %7.1f | %5d |\n",
      r.phase.c_str(), static_cast<double>(r.s.latencies_ms.size()) / r.seconds,
      Percentile(r.s.latencies_ms, 0.5), Percentile(r.s.latencies_ms, 0.99),
      r.s.latencies_ms.empty() ? NAN : *std::max_element(r.s.latencies_ms.begin(), r.s.latencies_ms.end()),
      r.s.failures, r.s.states / r.seconds, r.s.max_state_gap_ms, r.rss_mb, r.hwm_mb, r.fds);
}

int Load(const std::string& rovbench, int connections, double phase_s) {
  Live live(rovbench, {"--port", "0"});
  const int port = live.port();
  // The crowd needs more descriptors than the usual soft limit of 1024; the server was started first
  // and keeps its own.
  rlimit lim{};
  getrlimit(RLIMIT_NOFILE, &lim);
  lim.rlim_cur = lim.rlim_max;
  setrlimit(RLIMIT_NOFILE, &lim);

  std::vector<Row> rows;
  const auto phase = [&](const std::string& name, WellBehaved& wb) {
    wb.Take();
    const auto t0 = Clock::now();
    int peak_fds = 0;
    while (Since(t0) < phase_s) {
      std::this_thread::sleep_for(100ms);
      peak_fds = std::max(peak_fds, live.Fds());
    }
    rows.push_back(
        {name, Since(t0), wb.Take(), live.StatusKb("VmRSS") / 1024, live.StatusKb("VmHWM") / 1024, peak_fds});
  };

  std::string notes;
  {
    WellBehaved wb(port);
    std::this_thread::sleep_for(1s);  // warm-up: the first requests and the first states
    std::fprintf(stderr, "server_load: alone\n");
    phase("alone", wb);

    // The faults that need a connection of their own connect first: the crowd takes every place left.
    const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
    auto flooder = std::make_unique<lb::WsClient>(port, "");
    lb::WsClient stuck(port, "", /*receive_buffer=*/4096);  // never reads
    const int trickle_fd = Connect(port);
    SendAll(trickle_fd, "GET / HTTP/1.1\r\n" + host + "X-Slow: ");
    std::vector<int> crowd;
    for (int i = 0; i < connections; ++i) {
      const int fd = Connect(port);
      if (fd < 0) continue;
      if (i % 3 == 0) SendAll(fd, "GET /assets/big.js HTTP/1.1\r\n" + host + "\r\n");
      if (i % 3 == 1) SendAll(fd, "GET / HTTP/1.1\r\n" + host);
      crowd.push_back(fd);
    }
    // The request trickled in, a byte each 0.5 s, and the flood of axes.
    std::atomic<bool> stop{false};
    std::atomic<double> trickle_closed_s{NAN};
    std::jthread trickle([&] {
      const auto t0 = Clock::now();
      while (!stop) {
        bool closed = false;
        const std::string got = Drain(trickle_fd, 500, closed);
        if (closed || !got.empty()) {
          trickle_closed_s = Since(t0);
          break;
        }
        SendAll(trickle_fd, "a");
      }
    });
    std::atomic<long> flood_sent{0};
    std::string flood_end;
    std::jthread flood([&] {
      try {
        while (!stop) {
          flooder->Write(R"({"type":"axes","axes":[0,0,0,0,0,0]})");
          ++flood_sent;
        }
      } catch (const std::exception& e) {
        flood_end = e.what();
      }
    });

    std::fprintf(stderr, "server_load: %zu connections open, under load\n", crowd.size());
    phase("under load", wb);
    stop = true;
    flood.join();
    trickle.join();
    close(trickle_fd);

    // What each kind of fault got.
    int refused = 0, answered = 0, open = 0, closed_silently = 0;
    for (const int fd : crowd) {
      bool closed = false;
      const std::string got = Drain(fd, 5, closed);
      if (got.rfind("HTTP/1.1 503", 0) == 0) {
        ++refused;
      } else if (got.rfind("HTTP/1.1 200", 0) == 0) {
        ++answered;
      } else if (closed) {
        ++closed_silently;
      } else {
        ++open;
      }
    }
    int notices = 0, states_read = 0;
    {
      std::string text;
      const auto t0 = Clock::now();
      while (Since(t0) < 2 && !flooder->TryRead(text, 1s)) {
        if (text.find("too many messages") != std::string::npos) ++notices;
        ++states_read;
      }
    }
    std::string text;
    boost::beast::error_code ec;
    long stuck_bytes = 0;
    // Reading makes it a client like any other; 3 s of that is enough to see whether it was dropped.
    const auto read_from = Clock::now();
    while (Since(read_from) < 3 && !(ec = stuck.TryRead(text, 2s)))
      stuck_bytes += static_cast<long>(text.size());
    std::ostringstream n;
    n << "- " << crowd.size() << " connections: " << refused << " refused with 503, " << answered
      << " answered (their request was whole) and held, " << open << " held open, " << closed_silently
      << " closed without an answer (by the request timeout)\n"
      << "- the trickled request: "
      << (std::isnan(trickle_closed_s) ? std::string("still open at the end")
                                       : "closed after " + std::to_string(trickle_closed_s.load()) + " s")
      << "\n- the flooder: " << flood_sent << " messages in " << phase_s << " s ("
      << static_cast<double>(flood_sent) / phase_s << "/s), " << notices << " error notice(s) among the "
      << states_read << " messages it read afterwards"
      << (flood_end.empty() ? "" : "; it ended: " + flood_end) << "\n- the client that never read: "
      << (!ec ? std::string("still connected (its buffers were not full yet)")
              : "dropped by the server (" + ec.message() + ")")
      << " after its buffers gave " << stuck_bytes << " bytes\n";
    notes = n.str();
    for (const int fd : crowd) close(fd);
    flooder.reset();
    std::this_thread::sleep_for(1s);
    std::fprintf(stderr, "server_load: after\n");
    phase("after", wb);
  }
  std::printf("server_load: rovbench live on port %d, %d connections, %.0f s a phase\n\n", port, connections,
              phase_s);
  std::printf(
      "| phase      | req/s     | p50 ms    | p99 ms    | max ms    | failures | states/s | max gap ms | RSS "
      "MB  | "
      "HWM MB  | fds   |\n");
  std::printf(
      "|------------|-----------|-----------|-----------|-----------|----------|----------|------------|-----"
      "----|"
      "---------|-------|\n");
  for (const Row& r : rows) PrintRow(r);
  std::printf("\n%s", notes.c_str());
  std::printf(
      "(RSS MB: VmRSS at the end of the phase; HWM MB: VmHWM, the peak so far; fds: the server's most "
      "open descriptors during the phase)\n");
  return live.Stop(SIGINT, 10s) == 0 ? 0 : 1;
}

int Soak(const std::string& rovbench, double rate, double duration, double warmup_s) {
  char rate_s[32], duration_s[32];
  std::snprintf(rate_s, sizeof rate_s, "%g", rate);
  std::snprintf(duration_s, sizeof duration_s, "%g", duration);
  const auto start = Clock::now();
  Live live(rovbench, {"--port", "0", "--rate", rate_s, "--duration", duration_s});
  lb::WsClient ws(live.port(), "");
  // Axes as the page sends them, a slow turn and a little surge so the plant does some work.
  std::atomic<bool> stop{false};
  double rss_warm = NAN, rss_max = 0, rss_last = NAN;
  std::atomic<bool> warm{false};
  std::thread sampler([&] {
    while (!stop) {
      std::this_thread::sleep_for(1s);
      if (!warm) continue;
      const double rss = live.StatusKb("VmRSS");
      if (std::isnan(rss)) continue;
      if (std::isnan(rss_warm)) rss_warm = rss;
      rss_max = std::max(rss_max, rss);
      rss_last = rss;
    }
  });
  double t0 = NAN, last_t = NAN, drift = 0, max_drift = 0, wall_span = 0;
  Clock::time_point w0{}, next_axes = Clock::now();
  long states = 0, back_steps = 0;
  std::string end;
  try {
    for (;;) {
      if (Clock::now() >= next_axes) {
        ws.Write(R"({"type":"axes","axes":[0.2,0,0,0,0,0.05]})");
        next_axes += 100ms;
      }
      std::string text;
      const boost::beast::error_code ec = ws.TryRead(text, 5s);
      if (ec) {
        end = ec.message();
        break;
      }
      const auto now = Clock::now();
      const std::size_t at = text.find(R"("t":)");
      if (text.find(R"("type":"state")") == std::string::npos || at == std::string::npos) continue;
      const double t = std::strtod(text.c_str() + at + 4, nullptr);
      ++states;
      if (!std::isnan(last_t) && t < last_t) ++back_steps;
      last_t = t;
      if (!warm && Since(start) >= warmup_s) {
        warm = true;
        t0 = t;
        w0 = now;
      }
      if (warm) {
        wall_span = std::chrono::duration<double>(now - w0).count();
        drift = (t - t0) - rate * wall_span;
        max_drift = std::max(max_drift, std::abs(drift));
      }
    }
  } catch (const std::exception& e) {
    end = e.what();
  }
  stop = true;
  sampler.join();
  const int status = live.Stop(0, 30s);
  const double total_wall = Since(start);
  std::printf("server_load soak: rovbench live --rate %g --duration %g, a client attached\n\n", rate,
              duration);
  std::printf("| figure | value |\n|---|---|\n");
  std::printf("| wall time, start to exit | %.2f s (ideal %.2f s) |\n", total_wall, duration / rate);
  std::printf("| states received | %ld (%.1f/s); time went back %ld times |\n", states,
              static_cast<double>(states) / total_wall, back_steps);
  std::printf("| last simulated time seen | %.3f s |\n", last_t);
  std::printf("| RSS after %.0f s warm-up | %.0f kB |\n", warmup_s, rss_warm);
  std::printf("| RSS at the end, largest | %.0f kB, %.0f kB (growth %+.0f kB, largest %+.0f kB) |\n",
              rss_last, rss_max, rss_last - rss_warm, rss_max - rss_warm);
  std::printf("| simulated rate over %.2f s after warm-up | %.3f x real time (asked %g) |\n", wall_span,
              wall_span > 0 ? (last_t - t0) / wall_span : NAN, rate);
  std::printf(
      "| drift at the end, largest: (t - t0) - rate (w - w0) | %+.3f s, %.3f s of simulated time (%.2f ms, "
      "%.2f ms of wall time) |\n",
      drift, max_drift, 1e3 * drift / rate, 1e3 * max_drift / rate);
  std::printf("| end of the connection | %s; exit status %d |\n", end.c_str(), status);
  return status == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> flags;
  std::string mode = argc > 1 ? argv[1] : "";
  for (int i = 2; i + 1 < argc; i += 2) flags[argv[i]] = argv[i + 1];
  const auto flag = [&](const std::string& name, const std::string& fallback) {
    const auto it = flags.find(name);
    return it == flags.end() ? fallback : it->second;
  };
  const std::string rovbench = flag("--rovbench", "build/release/rovbench");
  try {
    if (mode == "load")
      return Load(rovbench, std::stoi(flag("--connections", "500")), std::stod(flag("--phase-s", "15")));
    if (mode == "soak") {
      return Soak(rovbench, std::stod(flag("--rate", "100")), std::stod(flag("--duration", "3600")),
                  std::stod(flag("--warmup-s", "5")));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "server_load: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr,
               "usage: server_load load --rovbench PATH [--connections N] [--phase-s S]\n"
               "       server_load soak --rovbench PATH [--rate R] [--duration S] [--warmup-s S]\n");
  return 2;
}
