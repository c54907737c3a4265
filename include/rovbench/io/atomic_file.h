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

/// `text` as the whole content of `path`, written the same way. IoError naming the path when the
/// system refuses the write (a full disk reported at close included).
void WriteTextAtomically(const std::string& path, const std::string& text);

}  // namespace rovbench
