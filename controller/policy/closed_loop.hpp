#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/playback/playback.hpp"
#include "controller/policy/anomaly_gate.hpp"
#include "controller/policy/correction_function.hpp"
#include "controller/uses.hpp"
#include "robot/kinematics.hpp"

namespace gaitcoach::controller {

// Pos_left, Pos_right of Algorithm 1: the soles' poses in the torso frame.
struct FeetPositions {
  Eigen::Isometry3d left = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d right = Eigen::Isometry3d::Identity();
};

// forwardKine(wc(t)): the soles where the leg commands put them.
FeetPositions forwardKine(const NaoKinematics& kinematics, const JointArray<double>& command);
// Pos += C: each sole moved along the torso's X and Y by its foot's correction (mm).
void add_correction(FeetPositions& pos, const FootCorrection& C);
// inverseKine(Pos_left, Pos_right): the legs solved back, HipYawPitch held at the command's
// (the papers' simplification); every other joint is the command's. Equal to
// apply_foot_correction(command, C) for pos = forwardKine(command) + C.
JointArray<double> inverseKine(const NaoKinematics& kinematics, const FeetPositions& pos,
                               const JointArray<double>& command);

// Algorithm 1 as the paper writes it by default; each addition (docs/deviations.md) is off until
// set.
struct ClosedLoopOptions {
  double K = AnomalyGate::kDefaultK;
  std::vector<SensorChannel> gated_channels{kAccX, kAccY};
  int smoothing_window = SensorSmoother::kDefaultWindow;  // control cycles
  // Addition: sigma_s(t) floored in the gate (0: none, the paper's).
  double sigma_floor = AnomalyGate::kDefaultSigmaFloor;
  // Addition (CorrectionStart): correct only once the player plays the full cycle and S holds
  // only readings from then on. false: from the first cycle position after the start-up blend.
  bool correction_start = false;
  // Addition: > 0, the applied correction follows the gated one at most this fast (mm/s, each
  // foot axis); 0, the paper's, applies it as it is, so it jumps in when the gate opens.
  double max_correction_rate_mm_per_s = 0.0;
  CyclePlayer::Options player;
};

// Algorithm 1 of the RoboCup paper, closed-loop walking using sensor-foot position couplings,
// as one trial's controller. The cycle is played by a CyclePlayer, so the controller runs at
// any control rate; t is the player's position in the cycle.
class ClosedLoopController : public CycleController {
 public:
  // The cycle, gate and kinematics must outlive the controller.
  ClosedLoopController(const WalkCycle& cycle, const AnomalyGate& gate,
                       std::shared_ptr<const CorrectionFunction> correction,
                       const NaoKinematics& kinematics, double cycle_s,
                       const ClosedLoopOptions& options);

  JointCommand step(const SensorFrame& frame) override;
  int cycle_position() const override { return player_.position(); }

  // What the last step did, for recordings and tests (last_correction: what was applied).
  bool gate_fired() const { return gate_fired_; }
  const FootCorrection& last_correction() const { return last_correction_; }
  const std::array<double, kSensorChannelCount>& smoothed() const { return smoother_.mean(); }
  long corrections_applied() const { return corrections_applied_; }
  std::optional<long> corrected_cycles() const override { return corrections_applied_; }
  std::optional<FootCorrection> foot_correction() const override { return last_correction_; }
  std::optional<bool> gate_open() const override { return gate_fired_; }

 private:
  std::array<double, kSensorChannelCount> readSensors(const SensorFrame& frame) const;
  const std::array<double, kSensorChannelCount>& smooth(
      const std::array<double, kSensorChannelCount>& S);
  FootCorrection correction(int t, const std::array<double, kSensorChannelCount>& S) const;

  CyclePlayer player_;
  const AnomalyGate& gate_;
  std::shared_ptr<const CorrectionFunction> correction_;
  const NaoKinematics& kinematics_;
  ClosedLoopOptions options_;
  SensorSmoother smoother_;
  CorrectionStart start_;
  bool gate_fired_ = false;
  FootCorrection last_correction_;
  long corrections_applied_ = 0;
  double cycle_s_;
  std::array<double, 4> applied_{};  // the rate-limited correction, when there is a limit
};

// The closed-loop playback walk with a correction function (the learned LwrPolicy, or any
// other), as the evaluation harness runs it.
class ClosedLoopPolicy : public WalkPolicy {
 public:
  // Throws InputError for a null correction function, a sensor model whose T differs from the
  // cycle's, or options out of range.
  ClosedLoopPolicy(WalkCycle cycle, SensorModel sensors,
                   std::shared_ptr<const CorrectionFunction> correction,
                   double K = AnomalyGate::kDefaultK);
  ClosedLoopPolicy(WalkCycle cycle, SensorModel sensors,
                   std::shared_ptr<const CorrectionFunction> correction, ClosedLoopOptions options,
                   std::string name = "closed-loop");

  std::string name() const override { return name_; }
  std::unique_ptr<CycleController> start(double cycle_s) const override;
  // The same controller with its concrete type.
  std::unique_ptr<ClosedLoopController> start_closed_loop(double cycle_s) const;
  nlohmann::json describe() const override;

  const WalkCycle& cycle() const { return cycle_; }
  const AnomalyGate& gate() const { return gate_; }
  const ClosedLoopOptions& options() const { return options_; }

 private:
  WalkCycle cycle_;
  SensorModel sensors_;
  std::shared_ptr<const CorrectionFunction> correction_;
  ClosedLoopOptions options_;
  std::string name_;
  AnomalyGate gate_;
};

}  // namespace gaitcoach::controller
