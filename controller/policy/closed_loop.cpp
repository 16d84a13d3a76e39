#include "controller/policy/closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include "controller/uses.hpp"
#include "controller/walk/gait_common.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

FeetPositions forwardKine(const NaoKinematics& kinematics, const JointArray<double>& command) {
  FeetPositions pos;
  pos.left = kinematics.leg_fk(Side::kLeft, read_leg_angles(command, Side::kLeft));
  pos.right = kinematics.leg_fk(Side::kRight, read_leg_angles(command, Side::kRight));
  return pos;
}

void add_correction(FeetPositions& pos, const FootCorrection& C) {
  pos.left.translation().x() += 1e-3 * C.left_x_mm;
  pos.left.translation().y() += 1e-3 * C.left_y_mm;
  pos.right.translation().x() += 1e-3 * C.right_x_mm;
  pos.right.translation().y() += 1e-3 * C.right_y_mm;
}

JointArray<double> inverseKine(const NaoKinematics& kinematics, const FeetPositions& pos,
                               const JointArray<double>& command) {
  JointArray<double> next = command;
  const double hyp = command[LHipYawPitch];
  const IkResult left = kinematics.leg_ik(Side::kLeft, pos.left, IkMode::kFixedHipYawPitch, hyp);
  write_leg_angles(left.angles, Side::kLeft, next);
  const IkResult right = kinematics.leg_ik(Side::kRight, pos.right, IkMode::kFixedHipYawPitch, hyp);
  write_leg_angles(right.angles, Side::kRight, next);
  next[LHipYawPitch] = next[RHipYawPitch] = hyp;
  return next;
}

ClosedLoopController::ClosedLoopController(const WalkCycle& cycle, const AnomalyGate& gate,
                                           std::shared_ptr<const CorrectionFunction> correction,
                                           const NaoKinematics& kinematics, double cycle_s,
                                           const ClosedLoopOptions& options)
    : player_(cycle, cycle_s, options.player),
      gate_(gate),
      correction_(std::move(correction)),
      kinematics_(kinematics),
      options_(options),
      smoother_(options.smoothing_window),
      start_(options.smoothing_window, !options.correction_start),
      cycle_s_(cycle_s) {}

std::array<double, kSensorChannelCount> ClosedLoopController::readSensors(
    const SensorFrame& frame) const {
  return sensor_channels(frame);
}

const std::array<double, kSensorChannelCount>& ClosedLoopController::smooth(
    const std::array<double, kSensorChannelCount>& S) {
  return smoother_.add(S);
}

FootCorrection ClosedLoopController::correction(
    int t, const std::array<double, kSensorChannelCount>& S) const {
  const FootCorrection C = correction_->correction(t, {S[kAccX], S[kAccY]});
  for (double v : C.as_array()) {
    if (!std::isfinite(v)) {
      throw InputError("closed loop: the correction function gave a non-finite correction at t = " +
                       std::to_string(t));
    }
  }
  return C;
}

// Algorithm 1, one pass of its loop per control cycle.
JointCommand ClosedLoopController::step(const SensorFrame& frame) {
  gate_fired_ = false;
  last_correction_ = {};

  // S(t) <- readSensors()
  std::array<double, kSensorChannelCount> S = readSensors(frame);
  // S(t) <- smooth(S(t))
  S = smooth(S);

  // wc(t), at the robot's control rate; t is where the player is in the cycle.
  const JointArray<double> wc_t = player_.next(frame);
  const int t = player_.position();
  if (!start_.update(player_)) return full_stiffness(wc_t);

  // Pos_left, Pos_right <- forwardKine(wc(t))
  FeetPositions pos = forwardKine(kinematics_, wc_t);

  // if mu_s(t) - K sigma_s(t) <= S_s(t) <= mu_s(t) + K sigma_s(t) then C <- 0
  // else C <- correction(S(t))
  FootCorrection C;
  if (gate_.anomalous(t, S)) {
    gate_fired_ = true;
    C = correction(t, S);
  }

  if (options_.max_correction_rate_mm_per_s > 0) {
    // The rate limit, not in Algorithm 1 (docs/deviations.md).
    const double step_mm = options_.max_correction_rate_mm_per_s * cycle_s_;
    const auto wanted = C.as_array();
    for (std::size_t i = 0; i < applied_.size(); ++i) {
      applied_[i] += std::clamp(wanted[i] - applied_[i], -step_mm, step_mm);
    }
    C = FootCorrection::from_array(applied_);
  }

  // Pos_left <- Pos_left + C_left; Pos_right <- Pos_right + C_right
  add_correction(pos, C);

  // NextAction <- inverseKine(Pos_left, Pos_right). With C = 0 this is wc(t) itself (IK of
  // FK is the identity up to rounding), so it is not recomputed.
  const JointArray<double> next_action = C.is_zero() ? wc_t : inverseKine(kinematics_, pos, wc_t);
  if (!C.is_zero()) ++corrections_applied_;
  last_correction_ = C;

  // t <- t + 1 (mod T): the player's clock moves on at its next call.
  return full_stiffness(next_action);
}

ClosedLoopPolicy::ClosedLoopPolicy(WalkCycle cycle, SensorModel sensors,
                                   std::shared_ptr<const CorrectionFunction> correction, double K)
    : ClosedLoopPolicy(std::move(cycle), std::move(sensors), std::move(correction), [K] {
        ClosedLoopOptions o;
        o.K = K;
        return o;
      }()) {}

ClosedLoopPolicy::ClosedLoopPolicy(WalkCycle cycle, SensorModel sensors,
                                   std::shared_ptr<const CorrectionFunction> correction,
                                   ClosedLoopOptions options, std::string name)
    : cycle_(std::move(cycle)),
      sensors_(std::move(sensors)),
      correction_(std::move(correction)),
      options_(std::move(options)),
      name_(std::move(name)),
      gate_(sensors_, options_.K, options_.gated_channels, options_.sigma_floor) {
  if (!correction_) throw InputError(name_ + ": no correction function");
  if (cycle_.T() == 0) throw InputError(name_ + ": the walk cycle is empty");
  if (sensors_.T() != cycle_.T()) {
    throw InputError(name_ + ": the sensor model has T = " + std::to_string(sensors_.T()) +
                     " but the walk cycle has T = " + std::to_string(cycle_.T()));
  }
  if (!(std::isfinite(options_.max_correction_rate_mm_per_s) &&
        options_.max_correction_rate_mm_per_s >= 0)) {
    throw InputError(name_ + ": the correction rate limit must be a non-negative number of mm/s");
  }
  if (options_.smoothing_window < 1) {
    throw InputError(name_ + ": the smoothing window must be at least 1 control cycle");
  }
  if (!(options_.sigma_floor >= 0) || !std::isfinite(options_.sigma_floor)) {
    throw InputError(name_ + ": the sigma floor must be 0 or more");
  }
}

std::unique_ptr<ClosedLoopController> ClosedLoopPolicy::start_closed_loop(double cycle_s) const {
  return std::make_unique<ClosedLoopController>(cycle_, gate_, correction_, nao_kinematics(),
                                                cycle_s, options_);
}

std::unique_ptr<CycleController> ClosedLoopPolicy::start(double cycle_s) const {
  return start_closed_loop(cycle_s);
}

nlohmann::json ClosedLoopPolicy::describe() const {
  nlohmann::ordered_json j;
  j["policy"] = name_;
  j["algorithm"] = "RoboCup Algorithm 1 (sensor-foot position couplings)";
  j["T"] = cycle_.T();
  j["K"] = options_.K;
  nlohmann::json channels = nlohmann::json::array();
  for (SensorChannel c : options_.gated_channels) {
    channels.push_back(sensor_channel_names()[static_cast<std::size_t>(c)]);
  }
  j["gated_channels"] = channels;
  j["smoothing_window"] = options_.smoothing_window;
  // Each addition to Algorithm 1: false when off, else its value (docs/deviations.md).
  nlohmann::ordered_json additions;
  additions["correction_start"] = options_.correction_start;
  additions["sigma_floor"] = options_.sigma_floor > 0 ? nlohmann::ordered_json(options_.sigma_floor)
                                                      : nlohmann::ordered_json(false);
  additions["rate_limit"] = options_.max_correction_rate_mm_per_s > 0
                                ? nlohmann::ordered_json(options_.max_correction_rate_mm_per_s)
                                : nlohmann::ordered_json(false);
  j["additions"] = additions;
  if (options_.max_correction_rate_mm_per_s > 0) {
    j["max_correction_rate_mm_per_s"] = options_.max_correction_rate_mm_per_s;
  }
  return j;
}

}  // namespace gaitcoach::controller
