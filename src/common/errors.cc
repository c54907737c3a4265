#include "rovbench/common/errors.h"

#include <fmt/format.h>
#include <cstring>

namespace rovbench {

void ThrowIoError(const std::string& what, const std::string& path, int err) {
  throw IoError(fmt::format("{}: {}: {}", path, what, std::strerror(err)));
}

}  // namespace rovbench
