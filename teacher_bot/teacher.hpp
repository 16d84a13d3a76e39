#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "robot/foot_correction.hpp"
#include "robot/hip_correction.hpp"
#include "robot/observation.hpp"

namespace gaitcoach {

// Whoever gives real-time corrections during a demonstration (phase 3): the synthetic teacher
// here, or later a person holding a real Wiimote. The recording loop hands it what a watcher
// sees each control cycle and applies what it returns; it knows nothing else of the controller.
class Teacher {
 public:
  virtual ~Teacher() = default;

  // A new run begins on a fresh robot. `seed` is the run's seed, for a teacher with anything
  // random about it; a person ignores it.
  virtual void reset(std::uint64_t seed) = 0;
  // The correction the teacher gives at time_s (the run's clock), having seen `seen`.
  virtual FootCorrection correct(const Observation& seen, double time_s) = 0;

  virtual std::string name() const = 0;
  // Named numbers that describe the teacher, for the demonstration's log (units in the names).
  virtual std::vector<std::pair<std::string, double>> parameters() const { return {}; }
};

// The same, through the AAMAS paper's interface: the teacher's corrections are angle offsets on
// the hip roll and hip pitch joints of each leg.
class JointTeacher {
 public:
  virtual ~JointTeacher() = default;
  virtual void reset(std::uint64_t seed) = 0;
  virtual HipCorrection correct(const Observation& seen, double time_s) = 0;
  virtual std::string name() const = 0;
  virtual std::vector<std::pair<std::string, double>> parameters() const { return {}; }
};

}  // namespace gaitcoach
