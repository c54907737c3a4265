#include "exec_protocol.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>

namespace rovbench::bridge {
namespace {

using json = nlohmann::json;

// nlohmann's parser is iterative, but dump() and comparisons recurse: a reply of a million '[' (a
// line may be 16 MiB) would overflow the stack when quoted in a message. No reply of the protocol nests
// deeper than 3; 64 leaves room for a controller's own extras.
constexpr int kMaxDepth = 64;

[[noreturn]] void Refuse(const std::string& reason) { throw ProtocolFault(reason, false); }

// Parses `line`; `what` heads the messages ("start: the reply is" or "malformed reply:").
json ParseObject(const std::string& line, const char* what) {
  int depth = 0;
  bool too_deep = false;
  // The callback sees every opening bracket before the parser recurses into it.
  const json::parser_callback_t limit = [&](int d, json::parse_event_t event, json&) {
    if (event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) {
      depth = d + 1;
      if (depth > kMaxDepth) too_deep = true;
    }
    return !too_deep;
  };
  json j;
  try {
    j = json::parse(line, limit);
  } catch (const json::out_of_range& e) {
    Refuse(fmt::format("{}: a number beyond the range of a double (non-finite) ({}): {}", what, e.what(),
                       Excerpt(line)));
  } catch (const json::exception& e) {
    Refuse(fmt::format("{} not JSON ({}): {}", what, e.what(), Excerpt(line)));
  }
  if (too_deep) Refuse(fmt::format("{} nested deeper than {} levels: {}", what, kMaxDepth, Excerpt(line)));
  if (!j.is_object()) Refuse(fmt::format("{} not a JSON object: {}", what, Excerpt(line)));
  return j;
}

// {"type":"error","message":...}: the controller's own report.
void ThrowIfReported(const json& j, const std::string& line, const char* prefix) {
  const auto type = j.find("type");
  if (type == j.end() || *type != "error") return;
  const auto m = j.find("message");
  throw ProtocolFault(fmt::format("{}it reported an error: {}", prefix,
                                  m != j.end() && m->is_string() ? m->get<std::string>() : Excerpt(line)),
                      true);
}

}  // namespace

std::string Excerpt(const std::string& line) {
  constexpr std::size_t kMax = 200;
  return line.size() <= kMax ? line : line.substr(0, kMax) + "...";
}

ControllerOutput ParseReady(const std::string& line, int protocol) {
  const json ready = ParseObject(line, "start: the reply is");
  ThrowIfReported(ready, line, "start: ");
  const auto type = ready.find("type");
  if (type == ready.end() || *type != "ready")
    Refuse(fmt::format("start: expected {{\"type\":\"ready\"}}, got: {}", Excerpt(line)));
  if (const auto p = ready.find("protocol"); p != ready.end() && *p != protocol)
    Refuse(fmt::format("start: it speaks protocol {}, the harness {}", Excerpt(p->dump()), protocol));
  ControllerOutput output = ControllerOutput::Wrench;
  if (const auto o = ready.find("output"); o != ready.end()) {
    if (*o == "commands") {
      output = ControllerOutput::Commands;
    } else if (*o != "wrench") {
      Refuse(fmt::format("start: \"output\" must be \"wrench\" or \"commands\", got {}", Excerpt(o->dump())));
    }
  }
  return output;
}

VecX ParseStepReply(const std::string& line, const char* key, int size) {
  const json reply = ParseObject(line, "malformed reply:");
  ThrowIfReported(reply, line, "");
  const char* other = std::string_view(key) == "wrench" ? "commands" : "wrench";
  const auto it = reply.find(key);
  if (it == reply.end()) {
    if (reply.contains(other)) {
      Refuse(
          fmt::format("protocol error: the reply has \"{}\" but the ready message declared output \"{}\"{}",
                      other, key, std::string_view(key) == "wrench" ? " (the default)" : ""));
    }
    Refuse(fmt::format("malformed reply: no \"{}\": {}", key, Excerpt(line)));
  }
  if (!it->is_array()) Refuse(fmt::format("malformed reply: \"{}\" is not an array: {}", key, Excerpt(line)));
  if (static_cast<int>(it->size()) != size)
    Refuse(fmt::format("malformed reply: \"{}\" has {} entries, expected {}", key, it->size(), size));
  VecX out(size);
  for (int i = 0; i < size; ++i) {
    const json& v = (*it)[static_cast<std::size_t>(i)];
    if (!v.is_number())
      Refuse(fmt::format("malformed reply: \"{}\"[{}] is not a number: {}", key, i, Excerpt(v.dump())));
    out(i) = v.get<double>();
    if (!std::isfinite(out(i)))
      Refuse(fmt::format("malformed reply: \"{}\"[{}] is non-finite ({})", key, i, out(i)));
  }
  return out;
}

}  // namespace rovbench::bridge
