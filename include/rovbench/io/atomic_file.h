// Output files appear whole or not at all: content goes to a temporary file in the target's
// directory, which is renamed over the target only when writing succeeded.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace rovbench {

/// Calls write(tmp_path) to fill a temporary file next to `path`, then renames it to `path`.
/// If write throws, the temporary file is removed and the exception propagates; `path` is
/// untouched. A symbolic link is followed (the file it names is replaced, the link kept). A target
/// that exists and is not a regular file (a device such as /dev/null or /dev/full, a FIFO) is not
/// replaced: the content goes to a temporary in the system's temporary directory and is then copied
/// into it. InputError when `path` names no file or its directory does not exist (the user's
/// mistake); IoError "PATH: cannot write: REASON" when the system refuses (no permission, a
/// read-only file system, a directory in the file's place, a full device).
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp_path)>& write);

/// `text` as the whole content of `tmp`, the temporary of an atomic write of `path` (for a writer
/// that fills several files at once); IoError naming `path` with the system's reason.
void WriteTextToTemporary(const std::string& tmp, const std::string& path, std::string_view text);

/// `text` as the whole content of `path`, written the same way. IoError naming the path when the
/// system refuses the write (a full disk reported at close included).
void WriteTextAtomically(const std::string& path, const std::string& text);

}  // namespace rovbench
