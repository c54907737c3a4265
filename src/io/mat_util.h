// Reading one MAT variable with its declared size checked first (the MAT readers in results.cc and
// mat_interchange.cc). Private to src/io.
//
// matio allocates what a variable's header declares before it reads the data, so a corrupt header
// (dims 2^31 x 2^31) would ask for exabytes or, worse, for a wrapped small size. The header is read
// alone first (Mat_VarReadInfo), and the data is read only when the declared bytes can be in the file:
// no more than the file's size for a stored variable, and no more than 1032 times it for a
// zlib-compressed one (deflate's largest ratio is 1032:1).
#pragma once

#include <fmt/format.h>
#include <matio.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>

#include "rovbench/common/errors.h"

namespace rovbench::matutil {

inline constexpr std::uintmax_t kDeflateMaxRatio = 1032;

/// The variable `name`, read by Mat_VarRead, or nullptr when the file has none. InputError naming
/// the file and the variable when its declared size cannot be in the file.
inline matvar_t* ReadVariable(mat_t* mat, const char* name, const std::string& path) {
  matvar_t* info = Mat_VarReadInfo(mat, name);
  if (info == nullptr) return nullptr;
  std::size_t elements = 1;
  bool overflow = info->rank < 0 || info->rank > 32;
  for (int i = 0; !overflow && i < info->rank; ++i)
    overflow = __builtin_mul_overflow(elements, info->dims[i], &elements);
  const std::size_t element_bytes = info->class_type == MAT_C_CELL || info->class_type == MAT_C_STRUCT
                                        ? 8  // each element has at least its 8-byte tag in the file
                                        : std::max<std::size_t>(1, Mat_SizeOfClass(info->class_type));
  std::size_t bytes = 0;
  overflow = overflow || __builtin_mul_overflow(elements, element_bytes, &bytes);
  const bool compressed = info->compression == MAT_COMPRESSION_ZLIB;
  Mat_VarFree(info);
  std::error_code ec;
  const std::uintmax_t file = std::filesystem::file_size(path, ec);
  const std::uintmax_t limit = ec ? 0 : (compressed ? kDeflateMaxRatio : 1) * file;
  if (overflow) {
    throw InputError(fmt::format(
        "{}: variable '{}': its header declares more elements than any file can hold; the file is corrupt",
        path, name));
  }
  if (bytes > limit) {
    throw InputError(fmt::format(
        "{}: variable '{}': its header declares {} bytes of data, more than the {}-byte file can hold{}; the "
        "file is corrupt",
        path, name, bytes, file, compressed ? " even compressed" : ""));
  }
  return Mat_VarRead(mat, name);
}

}  // namespace rovbench::matutil
