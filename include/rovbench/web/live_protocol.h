// The live mode's WebSocket protocol (`rovbench live`, ws://127.0.0.1:PORT/ws; the page's side is in
// docs/viewer.md): the client's messages parsed into commands for a LiveSimulation, and the
// server's messages formatted from one. JSON text messages, one object each, with a "type".
//
// Client to server:
//   {"type": "axes", "axes": [6]}          stick axes in [-1, 1] (surge, sway, heave, roll, pitch, yaw)
//   {"type": "thrusters", "volts": [n]}    thruster commands [V], manual mode
//   {"type": "setpoint", "eta": [6]}       the controller's set-point eta_d [m, rad] (NED), controller mode
//   {"type": "reset"}                      back to the initial state and time 0
// Server to client:
//   hello (first, once per client), state (the run, 30 times a second), error (a bad message's reply
//   or the run's failure, {"type": "error", "message": "..."}).
// A bad message is answered with an error naming what was wrong and changes nothing: JSON cannot
// spell NaN or infinity, a number too large for a double does not parse, and LiveSimulation refuses
// the rest (out-of-range axes, a command in the wrong mode), so no such number reaches the thrusters.
#pragma once

#include <string>

#include "rovbench/model/types.h"
#include "rovbench/sim/live.h"

namespace rovbench::web {

enum class LiveMessageType { kAxes, kThrusters, kSetpoint, kReset };

/// A client message, parsed and checked for its shape (not yet for its values: the simulation
/// checks those against its mode and limits).
struct LiveMessage {
  LiveMessageType type = LiveMessageType::kReset;
  std::string type_name;  ///< as the client spelled it ("axes", ...), for the replies
  VecX values;            ///< axes (6), volts (thruster count) or eta (6); empty for reset
};

/// Parses one client message for a vehicle of `thruster_count` thrusters. Throws InputError whose
/// message is the reply's text: `a message must be a JSON object with a "type"` (not JSON, not an
/// object, no string "type"); `unknown message type 'T' (expected axes, thrusters, setpoint or
/// reset)`; `T message: 'K' must be an array of N numbers` (missing, not an array, wrong size) or
/// `T message: 'K' entry I is not a number` (I from 1). Members other than "type" and the array are
/// ignored.
LiveMessage ParseLiveMessage(const std::string& text, int thruster_count);

/// Gives `message` to `sim` (reset: LiveSimulation::Reset). Throws InputError "T message: ..." with
/// the simulation's reason when it refuses the values, having changed nothing, and "T message: N
/// values, expected 6" for axes or a set-point of another size (a message not made by
/// ParseLiveMessage).
void ApplyLiveMessage(const LiveMessage& message, LiveSimulation& sim);

/// The reply to a refused message or the notice of a failed run: {"type":"error","message":...}.
std::string LiveErrorJson(const std::string& message);

/// What the hello message tells a new client besides the simulation's own state.
struct LiveSession {
  std::string controller;         ///< the controller's label; ignored in manual mode (null)
  double rate = 1.0;              ///< multiple of real time
  double control_period_s = 0.0;  ///< plant step and controller period [s]
  int thrusters = 0;              ///< n, the size of "volts"
};

/// The first message a client receives: {"type":"hello","mode":"manual"|"controller",
/// "controller":label|null,"rate","control_period_s","thrusters","setpoint":[6]|null}.
std::string LiveHelloJson(const LiveSimulation& sim, const LiveSession& session);

/// The run now: {"type":"state","t":s,"eta":[6],"nu":[6],"u":[n],"thrust":[n],"setpoint":[6]|null,
/// "axes":[6]} with t [s], eta [m, rad] (NED), nu [m/s, rad/s] (body), u [V], thrust [N]. Numbers have
/// 9 significant digits, the most a float32 (what the page draws in) can tell apart.
std::string LiveStateJson(const LiveSimulation& sim);

}  // namespace rovbench::web
