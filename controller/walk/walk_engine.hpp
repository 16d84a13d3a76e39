#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "controller/uses.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// A walk algorithm as the papers use one: a black box that turns each cycle's sensor frame into
// the joint command vector for walking straight forward. It starts from standing and stops
// cleanly (back to standing) when asked.
class WalkEngine {
 public:
  virtual ~WalkEngine() = default;
  virtual std::string name() const = 0;
  // The engine's parameters as it runs them, for recordings and cycle.json.
  virtual nlohmann::json parameters() const = 0;
  // The command for this cycle. The first call starts walking from standing.
  virtual JointCommand step(const SensorFrame& frame) = 0;
  // Position in the walk cycle, 0..1 (a cycle is two steps, left swing first), while walking.
  virtual std::optional<double> phase() const = 0;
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
