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

}  // namespace

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp_path)>& write) {
  if (path.empty()) ThrowCannotWrite("(empty path)", "no file name given");
  const fs::path target(path);
  if (!target.has_filename()) ThrowCannotWrite(path, "not a file name");
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();

  std::error_code ec;
  const fs::file_status dir_status = fs::status(dir, ec);
  if (dir_status.type() == fs::file_type::not_found) {
    ThrowCannotWrite(path, fmt::format("directory {} does not exist", dir.string()));
  }
  if (ec) ThrowCannotWrite(path, fmt::format("{}: {}", dir.string(), ec.message()));
  if (!fs::is_directory(dir_status)) {
    ThrowCannotWrite(path, fmt::format("{} is not a directory", dir.string()));
  }
  if (fs::is_directory(fs::status(target, ec))) ThrowCannotWrite(path, "is a directory");

  // The temp file is created here, not by the writer, so that an unwritable directory is
  // reported with errno's reason before any work is done, and so that libraries that exit the
  // process when they cannot open their output (PLplot) never meet that case.
  const std::string tmp = TempPathFor(path);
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

void WriteTextAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) ThrowIoError("cannot write", path, errno);
    int err = 0;
    if (std::fwrite(text.data(), 1, text.size(), f) != text.size()) err = errno;
    // fclose flushes, so it can be the first to report a full disk.
    if (std::fclose(f) != 0 && err == 0) err = errno;
    if (err != 0) ThrowIoError("cannot write", path, err);
  });
}

}  // namespace rovbench
