#include "interrupt.h"

#include <fmt/format.h>
#include <signal.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

#include "cli_util.h"
#include "rovbench/common/errors.h"

namespace rovbench::cli {

namespace {

// Lock-free, so writing them is async-signal-safe.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

struct sigaction g_old_int, g_old_term;

extern "C" void OnSignal(int sig) {
  // The first signal wins: a SIGTERM after a SIGINT is the default action's (SA_RESETHAND).
  int none = 0;
  g_signal.compare_exchange_strong(none, sig);
  g_stop.store(true);
}

}  // namespace

StopOnSignals::StopOnSignals() {
  g_stop = false;
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: a second Ctrl-C ends the process at once. SA_RESTART: reads and writes in flight
  // (an --exec controller's pipe) go on rather than fail with EINTR.
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

const std::atomic<bool>* StopOnSignals::flag() const { return &g_stop; }

int StopOnSignals::signal() const { return g_signal.load(); }

std::string StopOnSignals::name() const {
  return signal() == SIGINT ? "SIGINT" : signal() == SIGTERM ? "SIGTERM" : "no signal";
}

JournalKey KeyFromFlags(const CLI::App* cmd, const std::set<std::string>& ignored,
                        const std::set<std::string>& files) {
  JournalKey key;
  for (const CLI::Option* opt : cmd->get_options()) {
    const std::string name = opt->get_name();
    if (opt->count() == 0 || ignored.count(name) != 0) continue;
    std::string value;
    for (const std::string& r : opt->results()) value += (value.empty() ? "" : ",") + r;
    if (name == "--batch") value = value == "off" ? "off" : "lanes";
    key.emplace_back(name, value);
    if (files.count(name) == 0) continue;
    // FILE:CLASS (--python) names the file before the colon.
    std::string file = value;
    if (name == "--python" && file.rfind(':') != std::string::npos) file = file.substr(0, file.rfind(':'));
    std::ifstream in(file, std::ios::binary);
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a: a change detector, not a security measure
    for (std::istreambuf_iterator<char> it(in), end; it != end; ++it)
      h = (h ^ static_cast<unsigned char>(*it)) * 1099511628211ull;
    key.emplace_back(name + " file", in ? fmt::format("fnv1a64:{:016x}", h) : "(unreadable)");
  }
  return key;
}

void CreateOutputDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) ThrowIoError("cannot create the directory", dir, ec.value());
}

OutputJournal::OutputJournal(const std::string& dir, const std::string& name, JournalKey key, bool resume)
    : dir_(dir), path_((std::filesystem::path(dir) / name).string()), key_(std::move(key)) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(path_, ec);
  if (resume && exists) {
    journal_ = std::make_unique<Journal>(path_, key_, true);
  } else if (exists) {
    PrintWarnings({path_ + ": the journal of an interrupted run is replaced (--resume continues it)"});
  }
}

const std::vector<std::string>& OutputJournal::records() const {
  static const std::vector<std::string> none;
  return journal_ ? journal_->records() : none;
}

void OutputJournal::Append(const std::string& record) {
  if (!journal_) {
    CreateOutputDirectory(dir_);
    journal_ = std::make_unique<Journal>(path_, key_, false);
  }
  journal_->Append(record);
}

void OutputJournal::Remove() {
  if (journal_) {
    journal_->Remove();
    journal_.reset();
    return;
  }
  // A run without a checkpoint (nothing completed before the end, or every item resumed) may
  // still face an old journal of the same directory: it is done with too.
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

}  // namespace rovbench::cli
