#include "rovbench/study/journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

constexpr char kMagic[4] = {'R', 'B', 'J', '1'};
constexpr const char* kFormat = "rovbench journal 1";
// A frame: the magic, the payload's length, the payload, its checksum.
constexpr std::size_t kFrameOverhead = sizeof kMagic + 2 * sizeof(std::uint64_t);
// Larger than any record rovbench writes (a suite item of 16 logged 300 s runs is ~25 MB): a length
// beyond it is damage, not a record to allocate for.
constexpr std::uint64_t kMaxPayload = std::uint64_t{1} << 32;

std::uint64_t Fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(p[i])) * 1099511628211ull;
  return h;
}

std::string Frame(const std::string& payload) {
  std::string f(kMagic, sizeof kMagic);
  const std::uint64_t n = payload.size(), sum = Fnv1a(payload.data(), payload.size());
  f.append(reinterpret_cast<const char*>(&n), sizeof n);
  f += payload;
  f.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  return f;
}

// The payloads of the complete frames of `bytes`, and where the last complete frame ends.
std::vector<std::string> Frames(const std::string& bytes, std::size_t* end) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (bytes.size() - pos >= kFrameOverhead &&
         std::memcmp(bytes.data() + pos, kMagic, sizeof kMagic) == 0) {
    std::uint64_t n = 0, sum = 0;
    std::memcpy(&n, bytes.data() + pos + sizeof kMagic, sizeof n);
    if (n > kMaxPayload || bytes.size() - pos - kFrameOverhead < n) break;
    const char* payload = bytes.data() + pos + sizeof kMagic + sizeof n;
    std::memcpy(&sum, payload + n, sizeof sum);
    if (sum != Fnv1a(payload, n)) break;
    out.emplace_back(payload, n);
    pos += kFrameOverhead + n;
  }
  *end = pos;
  return out;
}

std::string HeaderPayload(const JournalKey& key) {
  RecordWriter w;
  w.Str(kFormat);
  w.U64(key.size());
  for (const auto& [name, value] : key) {
    w.Str(name);
    w.Str(value);
  }
  return w.bytes();
}

JournalKey ReadHeader(const std::string& payload, const std::string& path) {
  RecordReader r(payload, path);
  if (r.Str() != kFormat) r.Fail();
  const std::uint64_t n = r.U64();
  JournalKey key;
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string name = r.Str();
    key.emplace_back(std::move(name), r.Str());
  }
  return key;
}

// Every entry that differs between the journal's key and this run's, for the message.
std::vector<std::string> Differences(const JournalKey& was, const JournalKey& now) {
  std::map<std::string, std::string> a(was.begin(), was.end()), b(now.begin(), now.end());
  auto shown = [](const std::string& v) { return v.empty() ? std::string("(not given)") : "'" + v + "'"; };
  std::vector<std::string> out;
  for (const auto& [name, value] : a) {
    const auto it = b.find(name);
    const std::string other = it == b.end() ? "" : it->second;
    if (other != value)
      out.push_back(fmt::format("{}: {} in the journal, {} now", name, shown(value), shown(other)));
  }
  for (const auto& [name, value] : b) {
    if (a.count(name) == 0 && !value.empty())
      out.push_back(fmt::format("{}: (not given) in the journal, {} now", name, shown(value)));
  }
  return out;
}

bool ReadFile(const std::string& path, std::string* bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (errno == ENOENT) return false;
    ThrowIoError("cannot read", path, errno);
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) ThrowIoError("cannot read", path, errno == 0 ? EIO : errno);
  *bytes = ss.str();
  return true;
}

// One write(2) of the whole frame where it fits (the usual case), retried on partial writes.
void WriteAll(int fd, const std::string& bytes, const std::string& path) {
  std::size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + off, bytes.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) ThrowIoError("cannot write", path, errno);
    off += static_cast<std::size_t>(n);
  }
}

}  // namespace

Journal::Journal(std::string path, const JournalKey& key, bool resume) : path_(std::move(path)) {
  std::string bytes;
  if (resume && ReadFile(path_, &bytes)) {
    std::size_t end = 0;
    std::vector<std::string> frames = Frames(bytes, &end);
    if (frames.empty()) {
      throw InputError(
          fmt::format("--resume: {}: not a rovbench journal (delete it to start afresh)", path_));
    }
    const std::vector<std::string> diff = Differences(ReadHeader(frames.front(), path_), key);
    if (!diff.empty()) {
      throw InputError(fmt::format(
          "--resume: {} was written by a run with other arguments ({}); rerun with the same arguments, "
          "or without --resume to start afresh",
          path_, fmt::join(diff, "; ")));
    }
    records_.assign(std::make_move_iterator(frames.begin() + 1), std::make_move_iterator(frames.end()));
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) ThrowIoError("cannot write", path_, errno);
    // A record cut short (the process killed while appending) is dropped, so that the next append
    // follows the last complete one.
    if (end < bytes.size() && ::ftruncate(fd_, static_cast<off_t>(end)) != 0) {
      const int err = errno;
      ::close(fd_);
      fd_ = -1;
      ThrowIoError("cannot write", path_, err);
    }
    resumed_ = true;
    return;
  }
  // A fresh journal: the header is written to a temporary and renamed, so that the file is never
  // seen without its header.
  const std::string tmp = fmt::format("{}.tmp.{}", path_, static_cast<long>(::getpid()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) ThrowIoError("cannot write", path_, errno);
  try {
    WriteAll(fd, Frame(HeaderPayload(key)), path_);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0 || ::rename(tmp.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    ThrowIoError("cannot write", path_, err);
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) ThrowIoError("cannot write", path_, errno);
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::Append(const std::string& payload) {
  if (fd_ < 0) throw std::logic_error("Journal::Append after Remove");
  // No fdatasync: the journal is for a process stopped or killed, whose written pages the kernel
  // keeps, not for a power cut; a sync per chunk would cost a scalar study of 10,000 samples tens
  // of seconds on a disk.
  WriteAll(fd_, Frame(payload), path_);
}

void Journal::Remove() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (::unlink(path_.c_str()) != 0 && errno != ENOENT) ThrowIoError("cannot remove", path_, errno);
}

long CountJournalRecords(const std::string& path) {
  std::string bytes;
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  std::ostringstream ss;
  ss << in.rdbuf();
  std::size_t end = 0;
  const std::vector<std::string> frames = Frames(ss.str(), &end);
  return frames.empty() ? 0 : static_cast<long>(frames.size()) - 1;
}

void RecordWriter::U64(std::uint64_t v) { bytes_.append(reinterpret_cast<const char*>(&v), sizeof v); }

void RecordWriter::F64(double v) { bytes_.append(reinterpret_cast<const char*>(&v), sizeof v); }

void RecordWriter::Str(const std::string& s) {
  U64(s.size());
  bytes_ += s;
}

void RecordWriter::Doubles(const double* v, std::size_t n) {
  bytes_.append(reinterpret_cast<const char*>(v), n * sizeof(double));
}

void RecordWriter::Matrix(const MatX& m) {
  U64(static_cast<std::uint64_t>(m.rows()));
  U64(static_cast<std::uint64_t>(m.cols()));
  Doubles(m.data(), static_cast<std::size_t>(m.size()));
}

void RecordWriter::Vector(const VecX& v) {
  U64(static_cast<std::uint64_t>(v.size()));
  Doubles(v.data(), static_cast<std::size_t>(v.size()));
}

void RecordReader::Fail() const { throw InputError(fmt::format("{}: damaged record", source_)); }

std::uint64_t RecordReader::U64() {
  std::uint64_t v = 0;
  if (bytes_.size() - pos_ < sizeof v) Fail();
  std::memcpy(&v, bytes_.data() + pos_, sizeof v);
  pos_ += sizeof v;
  return v;
}

double RecordReader::F64() {
  double v = 0;
  if (bytes_.size() - pos_ < sizeof v) Fail();
  std::memcpy(&v, bytes_.data() + pos_, sizeof v);
  pos_ += sizeof v;
  return v;
}

std::string RecordReader::Str() {
  const std::uint64_t n = U64();
  if (bytes_.size() - pos_ < n) Fail();
  std::string s = bytes_.substr(pos_, n);
  pos_ += n;
  return s;
}

void RecordReader::Doubles(double* v, std::size_t n) {
  if (n == 0) return;  // an empty matrix has no storage: memcpy must not see its null pointer
  if ((bytes_.size() - pos_) / sizeof(double) < n) Fail();
  std::memcpy(v, bytes_.data() + pos_, n * sizeof(double));
  pos_ += n * sizeof(double);
}

MatX RecordReader::Matrix() {
  const std::uint64_t rows = U64(), cols = U64();
  if (rows > bytes_.size() || cols > bytes_.size() || (rows > 0 && cols > bytes_.size() / rows)) Fail();
  MatX m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  Doubles(m.data(), static_cast<std::size_t>(m.size()));
  return m;
}

VecX RecordReader::Vector() {
  const std::uint64_t n = U64();
  if (n > bytes_.size()) Fail();
  VecX v(static_cast<Eigen::Index>(n));
  Doubles(v.data(), static_cast<std::size_t>(v.size()));
  return v;
}

}  // namespace rovbench
