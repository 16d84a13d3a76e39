#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "controller/uses.hpp"
#include "robot/foot_correction.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// The controller of one trial, the one interface the trial loop (loop/trial_loop.hpp) drives:
// called once per control cycle with that cycle's sensor frame, returns the command to write.
// A walk engine (walk/walk_engine.hpp), a cycle's playback and a closed loop are all one. The
// queries below are for recordings (loop/trial_record.hpp); each has an answer for a controller
// that does not do what it asks about.
class CycleController {
 public:
  virtual ~CycleController() = default;
  virtual JointCommand step(const SensorFrame& frame) = 0;
  // The walk-cycle position t of the last command, or -1 while coming from standing (and for a
  // controller that plays no recorded walk cycle, a walk engine).
  virtual int cycle_position() const { return -1; }
  // A walk engine's position in its own cycle, 0..1 (a cycle is two steps, left swing first),
  // while walking; nullopt otherwise.
  virtual std::optional<double> phase() const { return std::nullopt; }
  // How many of its control cycles so far sent a corrected command (the gate fired, or an
  // ungated correction was not zero); nullopt for a controller that never corrects.
  virtual std::optional<long> corrected_cycles() const { return std::nullopt; }
  // The displacement of the feet the last command carried (mm, zero while it carried none), for
  // recordings; nullopt for a controller that does not correct the feet.
  virtual std::optional<FootCorrection> foot_correction() const { return std::nullopt; }
  // Whether the last step's anomaly gate found a sensor outside its band; nullopt for a
  // controller without a gate.
  virtual std::optional<bool> gate_open() const { return std::nullopt; }
};

// A policy in the papers' sense, as the evaluation harness runs it: open-loop playback, advised
// open-loop, closed-loop with a learned correction policy, the sensor-joint policy, the
// hand-tuned one. It is the extension point of the harness: a new policy is a new subclass,
// and the harness does not change.
class WalkPolicy {
 public:
  virtual ~WalkPolicy() = default;
  virtual std::string name() const = 0;
  // A fresh controller for a trial on a robot with this control period.
  virtual std::unique_ptr<CycleController> start(double cycle_s) const = 0;
  virtual nlohmann::json describe() const { return {{"policy", name()}}; }
};

}  // namespace gaitcoach::controller
