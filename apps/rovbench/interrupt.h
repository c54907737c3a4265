// What `montecarlo` and `suite run` share for being interrupted and resumed
// (docs/montecarlo.md#interrupting-and-resuming): a stop flag raised by SIGINT and SIGTERM, and the
// configuration a journal is keyed by. The work itself, and the journal, are the library's.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "rovbench/study/journal.h"

namespace rovbench::cli {

/// While it lives, SIGINT and SIGTERM raise flag() instead of ending the process (a second signal
/// ends it at once, with the default action); the previous handlers come back on destruction.
class StopOnSignals {
 public:
  StopOnSignals();
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

  const std::atomic<bool>* flag() const;
  /// The signal that raised the flag (SIGINT or SIGTERM), 0 if none.
  int signal() const;
  /// The shell's convention for a process ended by the signal: 128 + its number (130, 143).
  int exit_status() const { return 128 + signal(); }
  /// "SIGINT" or "SIGTERM".
  std::string name() const;
};

/// The journal key of a command line: every option given on `cmd` except those in `ignored` (the
/// ones that change how a run goes, not its results: --threads, --quiet, --resume), by name with
/// its values; for the options in `files`, also a checksum of the file each names ("--vehicle
/// file"), so that an edited input is caught too. --batch is recorded as "lanes" or "off": auto
/// and a lane count give the same results, off does not.
JournalKey KeyFromFlags(const CLI::App* cmd, const std::set<std::string>& ignored,
                        const std::set<std::string>& files);

/// Creates `dir` (and its parents) for a command's output files and journal; IoError naming it with
/// the system's reason when refused.
void CreateOutputDirectory(const std::string& dir);

/// The journal `name` in the output directory `dir`: opened at once when `resume` finds one there,
/// else created (with the directory) at the first Append, so that input found bad while a run
/// starts leaves no directory behind.
class OutputJournal {
 public:
  OutputJournal(const std::string& dir, const std::string& name, JournalKey key, bool resume);
  const std::string& path() const { return path_; }
  /// The records of the journal resumed (none for a fresh run).
  const std::vector<std::string>& records() const;
  void Append(const std::string& record);
  /// Whether a journal is on the disk (a fresh run's appears with its first record).
  bool open() const { return journal_ != nullptr; }
  /// Deletes the journal: the run it recorded is complete and its files written.
  void Remove();

 private:
  std::string dir_, path_;
  JournalKey key_;
  std::unique_ptr<Journal> journal_;
};

}  // namespace rovbench::cli
