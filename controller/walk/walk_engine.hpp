#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "controller/cycle/policy.hpp"
#include "controller/uses.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// A walk algorithm as the papers use one: a black box that turns each cycle's sensor frame into
// the joint command vector for walking straight forward. It is a CycleController like any other
// (step() gives the command for this cycle, the first call starts walking from standing; phase()
// is its position in its cycle while walking), and it starts from standing and stops cleanly
// (back to standing) when asked.
class WalkEngine : public CycleController {
 public:
  virtual std::string name() const = 0;
  // The engine's parameters as it runs them, for recordings and cycle.json.
  virtual nlohmann::json parameters() const = 0;
  // Finish the step under way, then come back to standing.
  virtual void request_stop() = 0;
  virtual bool stopped() const = 0;
};

struct WalkEngineOptions {
  std::string engine = "zmp";  // "zmp" (preview control, the papers' W2) or "sine" (W1)
  double speed_mps = 0.1;
  double cycle_s = 0.02;                                // the robot's control period
  nlohmann::json overrides = nlohmann::json::object();  // parameter name -> value
};

// Throws InputError for an unknown engine or parameter, or a speed the engine cannot walk.
std::unique_ptr<WalkEngine> make_walk_engine(const WalkEngineOptions& options);

}  // namespace gaitcoach::controller
