// Checkpoints of long runs (rovbench montecarlo and suite run, docs/montecarlo.md#interrupting-and-
// resuming): completed work is appended to a journal as it completes, so that a run stopped by a
// signal continues where it stopped instead of starting again.
//
// The file: a header record with the run's configuration (named entries, compared one by one when
// a run resumes), then one record per completed batch of work. A record is framed (length, payload,
// FNV-1a checksum) and appended with a single write(2), so a record cut short by a crash is seen
// and dropped on reading, and the records before it are kept. Payloads hold doubles as their bits:
// a resumed run reproduces the uninterrupted one's files byte for byte. The encoding is the host's
// (little-endian on every platform rovbench builds on): a journal is read by the machine that
// wrote it, it is not an exchange format.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rovbench/model/types.h"

namespace rovbench {

/// Thrown by RunMonteCarlo and RunSuite when their stop flag was raised: the work that completed
/// before it was handed to the checkpoint callback; the rest was abandoned.
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run's configuration: (name, value) entries, e.g. {"--seed", "7"}, in a fixed order.
using JournalKey = std::vector<std::pair<std::string, std::string>>;

class Journal {
 public:
  /// The journal at `path` for a run of configuration `key`. Without `resume` a fresh journal
  /// replaces whatever is there. With `resume` an existing journal is opened and its records read
  /// back (records()); it must have been written for the same key, else InputError naming each
  /// entry that differs ("--seed: 1 in the journal, 2 now"); a missing journal starts a fresh one
  /// (resumed() false). A damaged end (a record cut short) is cut off. IoError when the system
  /// refuses to read or write the file.
  Journal(std::string path, const JournalKey& key, bool resume);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::string& path() const { return path_; }
  /// An existing journal was continued.
  bool resumed() const { return resumed_; }
  /// The payloads read back from an existing journal, in the order they were appended.
  const std::vector<std::string>& records() const { return records_; }
  /// Appends one record with one write(2) (not synced: a journal outlives its process, not a power
  /// cut); IoError naming the journal when refused.
  void Append(const std::string& payload);
  /// Closes and deletes the journal: the run it recorded completed.
  void Remove();

 private:
  std::string path_;
  int fd_ = -1;
  bool resumed_ = false;
  std::vector<std::string> records_;
};

/// The number of complete records after the header of the journal at `path`; 0 when there is no
/// journal or no complete record yet. For messages and for tests that wait on a run's progress.
long CountJournalRecords(const std::string& path);

/// Byte-exact payloads: values appended in order, read back in the same order.
class RecordWriter {
 public:
  void U64(std::uint64_t v);
  void I64(std::int64_t v) { U64(static_cast<std::uint64_t>(v)); }
  void F64(double v);
  void Bool(bool v) { U64(v ? 1 : 0); }
  void Str(const std::string& s);
  void Doubles(const double* v, std::size_t n);
  void Matrix(const MatX& m);
  void Vector(const VecX& v);
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads what RecordWriter wrote; InputError "JOURNAL: damaged record" when the payload ends early
/// or holds an impossible size.
class RecordReader {
 public:
  RecordReader(const std::string& bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}
  std::uint64_t U64();
  std::int64_t I64() { return static_cast<std::int64_t>(U64()); }
  double F64();
  bool Bool() { return U64() != 0; }
  std::string Str();
  void Doubles(double* v, std::size_t n);
  MatX Matrix();
  VecX Vector();
  bool AtEnd() const { return pos_ == bytes_.size(); }
  [[noreturn]] void Fail() const;

 private:
  const std::string& bytes_;
  std::string source_;
  std::size_t pos_ = 0;
};

}  // namespace rovbench
