#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "robot/foot_correction.hpp"
#include "robot/hip_correction.hpp"
#include "robot/observation.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {

// What a teacher asks of the recording loop besides its correction. A person presses a button
// to end the run (picking the robot up) or the session; a replayed stream or a controller that
// went away ends the recording. The synthetic teacher never asks.
enum class TeacherRequest : std::uint8_t {
  kNone,
  kEndRun,        // this run ends here; the session goes on with a fresh robot
  kEndSession,    // this session ends here; the next one, if any, begins
  kEndRecording,  // no session goes on: the teacher's hands are gone
};

// Whoever gives real-time corrections during a demonstration (phase 3): the synthetic teacher
// (bot_teacher.hpp), or a person holding a real Wiimote (person_teacher.hpp). The recording loop
// hands it what a watcher sees each control cycle and applies what it returns; it knows nothing
// else of the controller. Its corrections are in the interface it corrects through: Teacher
// moves the feet (the RoboCup paper's), HipTeacher offsets the hip joints (the AAMAS paper's).
template <typename Correction>
class CorrectingTeacher {
 public:
  virtual ~CorrectingTeacher() = default;

  // A new run begins on a fresh robot. `seed` is the run's seed, for a teacher with anything
  // random about it; a person ignores it.
  virtual void reset(std::uint64_t seed) = 0;
  // The correction the teacher gives at time_s (the run's clock), having seen `seen`.
  virtual Correction correct(const Observation& seen, double time_s) = 0;

  virtual std::string name() const = 0;
  // Named numbers that describe the teacher, for the demonstration's log (units in the names).
  virtual std::vector<std::pair<std::string, double>> parameters() const { return {}; }
  // Asked after every correct(): what the teacher wants of the recording beyond the correction.
  virtual TeacherRequest request() const { return TeacherRequest::kNone; }
};

// C = {C_X^left, C_Y^left, C_X^right, C_Y^right}: each sole moved along the torso's X and Y, mm.
using Teacher = CorrectingTeacher<FootCorrection>;
// The hip roll and hip pitch offsets of each leg, rad.
using HipTeacher = CorrectingTeacher<HipCorrection>;

}  // namespace gaitcoach::teacher
