#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "robot/foot_correction.hpp"
#include "robot/hip_correction.hpp"
#include "teacher_bot/hand_events.hpp"
#include "teacher_bot/handle_tilt.hpp"
#include "teacher_bot/teacher.hpp"
#include "teacher_bot/uses.hpp"
#include "teacher_bot/wiimote.hpp"

namespace gaitcoach::teacher {

// How a person's handles become corrections (docs/teacher.md, "A person at the handles").
struct PersonOptions {
  // Time constant of the low-pass on each handle's accelerometer (the gravity direction).
  double filter_s = 0.1;
  // The applied tilt follows the handles at most this fast, and returns to zero at this rate
  // when B is let go: the synthetic teacher's wrist rate.
  double max_rate_radps = 4.0;
  // Each axis is clamped to this far from the neutral pose: the synthetic teacher's wrist range
  // (30 mm of foot at the paper's gamma).
  double range_rad = 0.6;
  double gamma_mm_per_rad = kPaperGamma_mm_per_rad;  // the feet interface
  double joint_rad_per_handle_rad = 0.2;             // the joints interface, as BotHipTeacher
};

// Sets the option `name` (the names person_option_names() lists, as demo.json logs them);
// InputError naming the known ones for another name. Values are checked by PersonHands.
void set_person_option(PersonOptions& options, const std::string& name, double value);
std::vector<std::string> person_option_names();

// The Wiimote's buttons as the person uses them.
namespace person_button {
inline constexpr std::uint32_t kCorrect = hand_button::kB;        // held: the handles correct
inline constexpr std::uint32_t kEndRun = hand_button::kA;         // pressed: this run ends
inline constexpr std::uint32_t kNeutral = hand_button::kOne;      // pressed: the neutral pose
inline constexpr std::uint32_t kEndSession = hand_button::kHome;  // pressed: the session ends
}  // namespace person_button

// Both handles' tilts from the neutral pose.
struct HandsTilt {
  HandleTilt wiimote;
  HandleTilt nunchuk;
};

// The feet interface (RoboCup paper, Fig. 8): tilting a handle forward moves its foot along X
// (forward), rolling it moves the foot along Y toward the roll (rolled right, the foot goes
// right, -Y). In HandleAngles' slots, whose names are the paper's text's: the "yaw" slot (-> X)
// holds the forward tilt, the "pitch" slot (-> Y) the roll to the left.
HandleAngles foot_handle_angles(const HandsTilt& tilt);
// The joints interface (AAMAS paper, Fig. 2): rolling or tilting a handle bends its half of the
// robot toward the roll or the tilt, k radians of hip per radian of handle: the Nunchuk the left
// hip, the Wiimote the right. Bending right (forward) is a negative hip roll (pitch) on the Nao.
HipCorrection hip_correction(const HandsTilt& tilt, double joint_rad_per_handle_rad);

// A person's hands on the handles, read from a HandSource: each handle's accelerometer
// low-pass filtered into a gravity direction, its tilt from the gravity of the neutral pose (taken
// when the person presses 1), and the Wiimote's buttons. The applied tilt is the handles' while
// B is held (a dead-man switch) and zero otherwise, clamped to range_rad and moving at most
// max_rate_radps; zero until a neutral pose is taken. A press of A asks for the run's end, Home
// for the session's; a source that has finished asks for the recording's.
class PersonHands {
 public:
  // Throws InputError for an option that is not a finite number > 0 (filter_s may be 0).
  PersonHands(HandSource& source, PersonOptions options);

  // Reads the events that happened by now_s (the session's clock; never earlier than the last).
  void update(double now_s);
  // A new run begins: nothing applied, nothing asked; the neutral pose and buttons stay.
  void restart();

  const HandsTilt& applied() const { return applied_; }
  const HandsTilt& held() const { return held_; }  // the handles' own tilt (zero before neutral)
  bool neutral_known() const { return neutral_known_; }
  bool correcting() const { return neutral_known_ && (buttons_ & person_button::kCorrect); }
  // What the last update asked for (kEndRecording above kEndSession above kEndRun).
  TeacherRequest request() const { return request_; }
  const PersonOptions& options() const { return options_; }
  HandSource& source() const { return source_; }

 private:
  HandSource& source_;
  PersonOptions options_;
  GravityFilter wiimote_filter_;
  GravityFilter nunchuk_filter_;
  Eigen::Vector3d wiimote_neutral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d nunchuk_neutral_ = Eigen::Vector3d::Zero();
  bool neutral_known_ = false;
  std::uint32_t buttons_ = 0;  // the Wiimote's
  HandsTilt held_;
  HandsTilt applied_;
  TeacherRequest request_ = TeacherRequest::kNone;
  double last_now_s_ = 0.0;
  bool started_ = false;
};

// A person correcting the feet through the Wiimote and Nunchuk. The run's clock is continued
// across runs into a session clock (each run starting where the last one's last correction was),
// which is what the hand source is read against. Sees nothing of the Observation: a person's eyes
// are their own.
class PersonTeacher : public Teacher {
 public:
  PersonTeacher(HandSource& source, PersonOptions options = {});
  void reset(std::uint64_t seed) override;
  FootCorrection correct(const Observation& seen, double time_s) override;
  std::string name() const override { return hands_.source().kind(); }
  std::vector<std::pair<std::string, double>> parameters() const override;
  TeacherRequest request() const override { return hands_.request(); }
  const PersonHands& hands() const { return hands_; }

 private:
  PersonHands hands_;
  WiimoteMapping mapping_;
  double clock_s_ = 0.0;
  double run_start_s_ = 0.0;
};

// The same person through the AAMAS paper's interface: the handles bend the hips.
class PersonHipTeacher : public HipTeacher {
 public:
  PersonHipTeacher(HandSource& source, PersonOptions options = {});
  void reset(std::uint64_t seed) override;
  HipCorrection correct(const Observation& seen, double time_s) override;
  std::string name() const override { return hands_.source().kind(); }
  std::vector<std::pair<std::string, double>> parameters() const override;
  TeacherRequest request() const override { return hands_.request(); }
  const PersonHands& hands() const { return hands_; }

 private:
  PersonHands hands_;
  double clock_s_ = 0.0;
  double run_start_s_ = 0.0;
};

}  // namespace gaitcoach::teacher
