#include "rovbench/io/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include "rovbench/common/errors.h"

namespace rovbench {

namespace fs = std::filesystem;

namespace {

// A path that cannot name an output file is the user's mistake (exit 2); a write the system refuses
// (permission, a full disk, a read-only file system) is a failure of the run (exit 1).
[[noreturn]] void ThrowCannotWrite(const std::string& path, const std::string& reason) {
  throw InputError(fmt::format("{}: cannot write: {}", path, reason));
}

// The pid keeps concurrent processes apart, the counter concurrent writes within one process
// (two threads, or a retry after a failed attempt whose temp could not be removed).
std::string TempPathFor(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  return fmt::format("{}.tmp.{}.{}", path, static_cast<long>(::getpid()), counter.fetch_add(1));
}

// A target that is not a regular file (a character device such as /dev/full or /dev/null, a FIFO)
// cannot be replaced by a rename, and replacing it would destroy it: the content is written to a
// temporary in the system's temporary directory (so that writers that need a seekable file, matio
// and PLplot, get one) and then copied into the target, whose refusal (ENOSPC on /dev/full) is
// reported like any other write error.
void WriteThroughTemporary(const std::string& path, const fs::path& target,
                           const std::function<void(const std::string& tmp_path)>& write) {
  std::error_code ec;
  fs::path tmp_dir = fs::temp_directory_path(ec);
  if (ec) tmp_dir = "/tmp";
  const std::string tmp =
      TempPathFor((tmp_dir / ("rovbench." + fs::path(path).filename().string())).string());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) ThrowIoError("cannot write", tmp, errno);
  ::close(fd);
  try {
    write(tmp);
    const int in = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    if (in < 0) ThrowIoError("cannot write", path, errno);
    // No O_TRUNC or O_CREAT: the target exists and is not a regular file.
    const int out = ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
    if (out < 0) {
      const int err = errno;
      ::close(in);
      ThrowIoError("cannot write", path, err);
    }
    int err = 0;
    char buf[1 << 16];
    for (;;) {
      const ssize_t n = ::read(in, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        err = errno;
        break;
      }
      if (n == 0) break;
      for (ssize_t off = 0; off < n && err == 0;) {
        const ssize_t w = ::write(out, buf + off, static_cast<std::size_t>(n - off));
        if (w < 0 && errno == EINTR) continue;
        if (w < 0) err = errno;
        if (w > 0) off += w;
      }
      if (err != 0) break;
    }
    if (::close(out) != 0 && err == 0) err = errno;
    ::close(in);
    if (err != 0) ThrowIoError("cannot write", path, err);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::remove(tmp, ec);
}

}  // namespace

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp_path)>& write) {
  if (path.empty()) ThrowCannotWrite("(empty path)", "no file name given");
  fs::path target(path);
  if (!target.has_filename()) ThrowCannotWrite(path, "not a file name");
  std::error_code ec;
  // A symbolic link is followed, as a plain write would follow it: the file it names is replaced
  // (and the link kept), or, for a link to a device, the device is written.
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    const fs::path resolved = fs::weakly_canonical(target, ec);
    if (!ec && resolved.has_filename()) target = resolved;
  }
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();

  const fs::file_status dir_status = fs::status(dir, ec);
  if (dir_status.type() == fs::file_type::not_found) {
    ThrowCannotWrite(path, fmt::format("directory {} does not exist", dir.string()));
  }
  if (ec) ThrowCannotWrite(path, fmt::format("{}: {}", dir.string(), ec.message()));
  if (!fs::is_directory(dir_status)) {
    ThrowCannotWrite(path, fmt::format("{} is not a directory", dir.string()));
  }
  // A directory where the file should be is refused by the system (EISDIR), like a full disk: the
  // user named a file correctly, the file system holds something else there. Exit status 1.
  const fs::file_status target_status = fs::status(target, ec);
  if (fs::is_directory(target_status)) ThrowIoError("cannot write", path, EISDIR);
  if (fs::exists(target_status) && !fs::is_regular_file(target_status)) {
    WriteThroughTemporary(path, target, write);
    return;
  }

  // The temp file is created here, not by the writer, so that an unwritable directory is
  // reported with errno's reason before any work is done, and so that libraries that exit the
  // process when they cannot open their output (PLplot) never meet that case.
  const std::string tmp = TempPathFor(target.string());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) ThrowIoError("cannot write", path, errno);
  ::close(fd);

  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }

  fs::rename(tmp, target, ec);
  if (ec) {
    const int err = ec.value();
    fs::remove(tmp, ec);
    ThrowIoError("cannot write", path, err);
  }
}

void WriteTextToTemporary(const std::string& tmp, const std::string& path, std::string_view text) {
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) ThrowIoError("cannot write", path, errno);
  int err = 0;
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size()) err = errno;
  // fclose flushes, so it can be the first to report a full disk.
  if (std::fclose(f) != 0 && err == 0) err = errno;
  if (err != 0) ThrowIoError("cannot write", path, err);
}

void WriteTextAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](const std::string& tmp) { WriteTextToTemporary(tmp, path, text); });
}

}  // namespace rovbench
