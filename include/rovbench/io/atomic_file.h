// Output files appear whole or not at all: content goes to a temporary file in the target's
// directory, which is renamed over the target only when writing succeeded.
#pragma once

#include <functional>
#include <string>

namespace rovbench {

/// Calls write(tmp_path) to fill a temporary file next to `path`, then renames it to `path`.
/// If write throws, the temporary file is removed and the exception propagates; `path` is
/// untouched. Throws InputError when the directory of `path` cannot be written.
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp_path)>& write);

}  // namespace rovbench
