// The live mode's WebSocket protocol: client messages parsed and refused with the reply the client
// sees, given to the simulation, and the hello and state messages the page parses.
#include "rovbench/web/live_protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "rovbench/control/factory.h"
#include "test_util.h"

namespace rovbench::web {
namespace {

using test::ErrorOf;
using test::Near;

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

constexpr int kThrusters = 6;

std::string ParseError(const std::string& text) {
  return ErrorOf([&] { ParseLiveMessage(text, kThrusters); });
}

TEST(ParseLiveMessage, ReadsEachType) {
  const LiveMessage axes = ParseLiveMessage(R"({"type":"axes","axes":[1,0,-0.5,0,0,0.25]})", kThrusters);
  EXPECT_EQ(axes.type, LiveMessageType::kAxes);
  EXPECT_EQ(axes.type_name, "axes");
  ASSERT_EQ(axes.values.size(), 6);
  EXPECT_EQ(axes.values(2), -0.5);
  EXPECT_EQ(axes.values(5), 0.25);
  const LiveMessage volts =
      ParseLiveMessage(R"({"volts":[1,2,3,4,5,6.5],"type":"thrusters","extra":true})", kThrusters);
  EXPECT_EQ(volts.type, LiveMessageType::kThrusters);
  EXPECT_EQ(volts.values(5), 6.5);
  const LiveMessage sp = ParseLiveMessage(R"({"type":"setpoint","eta":[1,2,3,0,0,3.14]})", kThrusters);
  EXPECT_EQ(sp.type, LiveMessageType::kSetpoint);
  EXPECT_EQ(sp.values(0), 1.0);
  const LiveMessage reset = ParseLiveMessage(R"({"type":"reset","axes":"ignored"})", kThrusters);
  EXPECT_EQ(reset.type, LiveMessageType::kReset);
  EXPECT_EQ(reset.values.size(), 0);
  // The thruster count is the vehicle's.
  EXPECT_EQ(ParseLiveMessage(R"({"type":"thrusters","volts":[1,2]})", 2).values.size(), 2);
}

TEST(ParseLiveMessage, ARefusedMessageGetsItsReplyText) {
  const std::string not_object = "a message must be a JSON object with a \"type\"";
  for (const char* text : {"", "not json", "[1,2]", "\"axes\"", "{}", R"({"type":3})", R"({"type":null})",
                           R"({"Type":"axes"})", R"({"type":"axes")"}) {
    EXPECT_EQ(ParseError(text), not_object) << text;
  }
  EXPECT_EQ(ParseError(R"({"type":"warp"})"),
            "unknown message type 'warp' (expected axes, thrusters, setpoint or reset)");
  EXPECT_EQ(ParseError(R"({"type":"Axes","axes":[0,0,0,0,0,0]})"),
            "unknown message type 'Axes' (expected axes, thrusters, setpoint or reset)");
}

TEST(ParseLiveMessage, ArraysMustHaveTheirSizeAndOnlyNumbers) {
  EXPECT_EQ(ParseError(R"({"type":"axes"})"), "axes message: 'axes' must be an array of 6 numbers");
  EXPECT_EQ(ParseError(R"({"type":"axes","axes":[0,0,0,0,0]})"),
            "axes message: 'axes' must be an array of 6 numbers");
  EXPECT_EQ(ParseError(R"({"type":"axes","axes":[0,0,0,0,0,0,0]})"),
            "axes message: 'axes' must be an array of 6 numbers");
  EXPECT_EQ(ParseError(R"({"type":"axes","axes":{"0":1}})"),
            "axes message: 'axes' must be an array of 6 numbers");
  EXPECT_EQ(ParseError(R"({"type":"axes","axes":0.5})"),
            "axes message: 'axes' must be an array of 6 numbers");
  EXPECT_EQ(ParseError(R"({"type":"thrusters","volts":[1,2,3,4,5]})"),
            "thrusters message: 'volts' must be an array of 6 numbers");
  EXPECT_EQ(ParseError(R"({"type":"setpoint","axes":[0,0,0,0,0,0]})"),
            "setpoint message: 'eta' must be an array of 6 numbers");
  EXPECT_EQ(ParseError(R"({"type":"axes","axes":[0,"1",0,0,0,0]})"),
            "axes message: 'axes' entry 2 is not a number");
  EXPECT_EQ(ParseError(R"({"type":"axes","axes":[0,0,0,0,0,null]})"),
            "axes message: 'axes' entry 6 is not a number");
  EXPECT_EQ(ParseError(R"({"type":"thrusters","volts":[true,0,0,0,0,0]})"),
            "thrusters message: 'volts' entry 1 is not a number");
  EXPECT_EQ(ParseError(R"({"type":"setpoint","eta":[0,0,[1],0,0,0]})"),
            "setpoint message: 'eta' entry 3 is not a number");
}

TEST(ParseLiveMessage, NoNonFiniteNumberGetsThrough) {
  // JSON has no NaN or infinity; a number beyond the doubles does not parse at all.
  const std::string not_object = "a message must be a JSON object with a \"type\"";
  EXPECT_EQ(ParseError(R"({"type":"axes","axes":[NaN,0,0,0,0,0]})"), not_object);
  EXPECT_EQ(ParseError(R"({"type":"axes","axes":[Infinity,0,0,0,0,0]})"), not_object);
  EXPECT_EQ(ParseError(R"({"type":"thrusters","volts":[1e999,0,0,0,0,0]})"), not_object);
  EXPECT_EQ(ParseError(R"({"type":"thrusters","volts":[-1e400,0,0,0,0,0]})"), not_object);
}

TEST(ApplyLiveMessage, GivesTheValuesToTheSimulationOrItsReasonBack) {
  LiveSimulation sim(Bench(), nullptr, {});
  ApplyLiveMessage(ParseLiveMessage(R"({"type":"axes","axes":[0.5,0,0,0,0,0]})", kThrusters), sim);
  EXPECT_EQ(sim.axes()(0), 0.5);
  EXPECT_EQ(ErrorOf([&] {
              ApplyLiveMessage(ParseLiveMessage(R"({"type":"axes","axes":[2,0,0,0,0,0]})", kThrusters), sim);
            }),
            "axes message: axes: entry 1 is 2, expected a number in [-1, 1]");
  EXPECT_EQ(sim.axes()(0), 0.5);  // refused: nothing changed
  ApplyLiveMessage(ParseLiveMessage(R"({"type":"thrusters","volts":[1,2,3,4,5,6]})", kThrusters), sim);
  sim.Advance(0.05);
  EXPECT_EQ(sim.command()(5), 6.0);
  EXPECT_EQ(ErrorOf([&] {
              ApplyLiveMessage(ParseLiveMessage(R"({"type":"setpoint","eta":[0,0,0,0,0,0]})", kThrusters),
                               sim);
            }),
            "setpoint message: setpoint: no controller is running (start with --controller)");
  ApplyLiveMessage(ParseLiveMessage(R"({"type":"reset"})", kThrusters), sim);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_TRUE(sim.command().isZero(0.0));
  // A hand-made message of the wrong size is refused rather than read past its end.
  LiveMessage short_axes;
  short_axes.type = LiveMessageType::kAxes;
  short_axes.type_name = "axes";
  short_axes.values = VecX::Zero(3);
  EXPECT_EQ(ErrorOf([&] { ApplyLiveMessage(short_axes, sim); }), "axes message: 3 values, expected 6");
  // A non-finite command that did not come through JSON is the simulation's to refuse.
  LiveMessage nan_volts = ParseLiveMessage(R"({"type":"thrusters","volts":[0,0,0,0,0,0]})", kThrusters);
  nan_volts.values(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorOf([&] { ApplyLiveMessage(nan_volts, sim); }),
            "thrusters message: thrusters: command 4 is not finite");
}

TEST(ApplyLiveMessage, AControllerTakesSetpointsAndRefusesThrusters) {
  LiveSimulation sim(Bench(), MakeController("pid-p", Bench()), {});
  ApplyLiveMessage(ParseLiveMessage(R"({"type":"setpoint","eta":[1,2,3,0,0,0.5]})", kThrusters), sim);
  ASSERT_TRUE(sim.setpoint().has_value());
  EXPECT_EQ((*sim.setpoint())(1), 2.0);
  EXPECT_EQ(ErrorOf([&] {
              ApplyLiveMessage(ParseLiveMessage(R"({"type":"thrusters","volts":[0,0,0,0,0,0]})", kThrusters),
                               sim);
            }),
            "thrusters message: thrusters: a controller is in charge; send axes or a set-point");
}

TEST(LiveJson, ErrorHelloAndStateAreWhatThePageParses) {
  const nlohmann::json e = nlohmann::json::parse(LiveErrorJson("bad \"thing\"\n"));
  EXPECT_EQ(e["type"], "error");
  EXPECT_EQ(e["message"], "bad \"thing\"\n");

  LiveSimulation manual(Bench(), nullptr, {});
  EXPECT_EQ(LiveHelloJson(manual, {"ignored", 2.0, 0.01, kThrusters}),
            R"({"control_period_s":0.01,"controller":null,"mode":"manual","rate":2.0,"setpoint":null,)"
            R"("thrusters":6,"type":"hello"})");
  LiveOptions opts;
  opts.initial_setpoint = (Vec6() << 1, 2, 3, 0, 0, 0.5).finished();
  LiveSimulation pid(Bench(), MakeController("pid-p", Bench()), opts);
  const nlohmann::json h = nlohmann::json::parse(LiveHelloJson(pid, {"PID-P", 1.0, 0.02, kThrusters}));
  EXPECT_EQ(h["mode"], "controller");
  EXPECT_EQ(h["controller"], "PID-P");
  EXPECT_EQ(h["control_period_s"], 0.02);
  EXPECT_EQ(h["setpoint"], nlohmann::json({1.0, 2.0, 3.0, 0.0, 0.0, 0.5}));

  manual.SetThrusters((VecX(6) << 1, 2, 3, 4, 5, 6).finished());
  manual.Advance(0.1);
  const std::string text = LiveStateJson(manual);
  EXPECT_TRUE(text.starts_with(R"({"type":"state","t":0.1,"eta":[)")) << text;
  const nlohmann::json s = nlohmann::json::parse(text);
  EXPECT_EQ(s["eta"].size(), 6u);
  EXPECT_EQ(s["nu"].size(), 6u);
  EXPECT_EQ(s["u"], nlohmann::json({1.0, 2.0, 3.0, 4.0, 5.0, 6.0}));
  EXPECT_EQ(s["thrust"].size(), 6u);
  EXPECT_TRUE(s["setpoint"].is_null());
  EXPECT_EQ(s["axes"], nlohmann::json({0.0, 0.0, 0.0, 0.0, 0.0, 0.0}));
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(s["nu"][static_cast<std::size_t>(i)].get<double>(), manual.state()(6 + i),
                1e-8 * std::abs(manual.state()(6 + i)) + 1e-300);
  }
  EXPECT_TRUE(nlohmann::json::parse(LiveStateJson(pid))["setpoint"].is_array());
}

}  // namespace
}  // namespace rovbench::web
