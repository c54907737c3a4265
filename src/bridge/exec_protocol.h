// The harness's side of reading the exec protocol's replies (docs/exec-protocol.md): a line from the
// controller's stdout parsed and checked, apart from the process that wrote it, so that the same code
// is what the controller meets and what tests/fuzz/exec_reply_fuzz.cc throws arbitrary bytes at.
// Private to src/bridge.
#pragma once

#include <stdexcept>
#include <string>

#include "rovbench/control/controller.h"
#include "rovbench/model/types.h"

namespace rovbench::bridge {

/// A reply the harness refuses; what() is the reason for the run's message. `reported` is true when
/// the controller itself sent {"type":"error"}: it may be exiting, so its exit status is worth a wait.
class ProtocolFault : public std::runtime_error {
 public:
  ProtocolFault(const std::string& reason, bool reported) : std::runtime_error(reason), reported_(reported) {}
  bool reported() const { return reported_; }

 private:
  bool reported_;
};

/// The first line of a reply, shortened for messages.
std::string Excerpt(const std::string& line);

/// The reply to "start": {"type":"ready"} with optional "protocol" (must be `protocol`) and "output"
/// ("wrench", the default, or "commands"). Throws ProtocolFault ("start: ...") otherwise.
ControllerOutput ParseReady(const std::string& line, int protocol);

/// The reply to "step": a JSON object whose array under `key` ("wrench", 6 entries [N, N m], or
/// "commands", n entries [V]) holds `size` finite numbers. Throws ProtocolFault otherwise, naming
/// the entry; a reply with the other key than the ready message declared is a protocol error.
VecX ParseStepReply(const std::string& line, const char* key, int size);

}  // namespace rovbench::bridge
