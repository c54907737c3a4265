#include "rovbench/web/live_protocol.h"

#include <fmt/format.h>

#include <iterator>
#include <nlohmann/json.hpp>
#include <vector>

#include "rovbench/common/errors.h"

namespace rovbench::web {

namespace {

VecX NumberArray(const nlohmann::json& msg, const char* key, Eigen::Index n) {
  const auto it = msg.find(key);
  if (it == msg.end() || !it->is_array() || static_cast<Eigen::Index>(it->size()) != n) {
    throw InputError(fmt::format("'{}' must be an array of {} numbers", key, n));
  }
  VecX v(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const nlohmann::json& e = (*it)[static_cast<std::size_t>(i)];
    if (!e.is_number()) throw InputError(fmt::format("'{}' entry {} is not a number", key, i + 1));
    v(i) = e.get<double>();
  }
  return v;
}

void AppendArray(fmt::memory_buffer& out, const char* key, const auto& v) {
  fmt::format_to(std::back_inserter(out), ",\"{}\":[", key);
  for (Eigen::Index i = 0; i < v.size(); ++i)
    fmt::format_to(std::back_inserter(out), "{}{:.9g}", i ? "," : "", v(i));
  out.push_back(']');
}

}  // namespace

LiveMessage ParseLiveMessage(const std::string& text, int thruster_count) {
  const nlohmann::json msg = nlohmann::json::parse(text, nullptr, false);
  if (msg.is_discarded() || !msg.is_object() || !msg.contains("type") || !msg["type"].is_string()) {
    throw InputError("a message must be a JSON object with a \"type\"");
  }
  LiveMessage m;
  m.type_name = msg["type"].get<std::string>();
  const auto array = [&](const char* key, Eigen::Index n) {
    try {
      return NumberArray(msg, key, n);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{} message: {}", m.type_name, e.what()));
    }
  };
  if (m.type_name == "axes") {
    m.type = LiveMessageType::kAxes;
    m.values = array("axes", 6);
  } else if (m.type_name == "thrusters") {
    m.type = LiveMessageType::kThrusters;
    m.values = array("volts", thruster_count);
  } else if (m.type_name == "setpoint") {
    m.type = LiveMessageType::kSetpoint;
    m.values = array("eta", 6);
  } else if (m.type_name == "reset") {
    m.type = LiveMessageType::kReset;
  } else {
    throw InputError(
        fmt::format("unknown message type '{}' (expected axes, thrusters, setpoint or reset)", m.type_name));
  }
  return m;
}

void ApplyLiveMessage(const LiveMessage& message, LiveSimulation& sim) {
  // A message built by hand rather than parsed could carry any size; Vec6 would take it unchecked.
  const bool six = message.type == LiveMessageType::kAxes || message.type == LiveMessageType::kSetpoint;
  if (six && message.values.size() != 6) {
    throw InputError(
        fmt::format("{} message: {} values, expected 6", message.type_name, message.values.size()));
  }
  try {
    switch (message.type) {
      case LiveMessageType::kAxes:
        sim.SetAxes(message.values);
        break;
      case LiveMessageType::kThrusters:
        sim.SetThrusters(message.values);
        break;
      case LiveMessageType::kSetpoint:
        sim.SetSetpoint(message.values);
        break;
      case LiveMessageType::kReset:
        sim.Reset();
        break;
    }
  } catch (const InputError& e) {
    throw InputError(fmt::format("{} message: {}", message.type_name, e.what()));
  }
}

std::string LiveErrorJson(const std::string& message) {
  return nlohmann::json{{"type", "error"}, {"message", message}}.dump();
}

std::string LiveHelloJson(const LiveSimulation& sim, const LiveSession& session) {
  const bool manual = sim.manual();
  nlohmann::json h = {{"type", "hello"},
                      {"mode", manual ? "manual" : "controller"},
                      {"controller", manual ? nlohmann::json(nullptr) : nlohmann::json(session.controller)},
                      {"rate", session.rate},
                      {"control_period_s", session.control_period_s},
                      {"thrusters", session.thrusters},
                      {"setpoint", nullptr}};
  if (const auto sp = sim.setpoint()) h["setpoint"] = std::vector<double>(sp->data(), sp->data() + 6);
  return h.dump();
}

std::string LiveStateJson(const LiveSimulation& sim) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "{{\"type\":\"state\",\"t\":{:.9g}", sim.time());
  AppendArray(out, "eta", sim.state().head<6>());
  AppendArray(out, "nu", sim.state().tail<6>());
  AppendArray(out, "u", sim.command());
  AppendArray(out, "thrust", sim.thrust());
  if (const auto sp = sim.setpoint()) {
    AppendArray(out, "setpoint", *sp);
  } else {
    fmt::format_to(std::back_inserter(out), ",\"setpoint\":null");
  }
  AppendArray(out, "axes", sim.axes());
  out.push_back('}');
  return fmt::to_string(out);
}

}  // namespace rovbench::web
