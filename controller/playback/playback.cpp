#include "controller/playback/playback.hpp"

#include <cmath>

#include "controller/uses.hpp"
#include "controller/walk/gait_common.hpp"

namespace gaitcoach::controller {

CyclePlayer::CyclePlayer(const WalkCycle& cycle, double cycle_s, Options options)
    : cycle_(cycle), cycle_s_(cycle_s), options_(options) {
  for (const auto& q : cycle.commands) {
    for (std::size_t j = 0; j < q.size(); ++j) mean_[j] += q[j] / cycle.T();
  }
}

JointArray<double> CyclePlayer::next(const SensorFrame& frame) {
  if (!start_) start_ = frame.joint_position_rad;
  const double elapsed = static_cast<double>(ticks_++) * cycle_s_;
  JointArray<double> q{};
  if (elapsed < options_.blend_s) {
    const double w = smoothstep(elapsed / options_.blend_s);
    for (std::size_t j = 0; j < q.size(); ++j) q[j] = (1 - w) * (*start_)[j] + w * mean_[j];
    position_ = -1;
    amplitude_ = 0.0;
    return q;
  }
  const double tau = (elapsed - options_.blend_s) / cycle_.timestep_s;
  const double whole = std::floor(tau + 1e-9);
  const double frac = std::max(0.0, tau - whole);
  const int t = static_cast<int>(whole);
  position_ = ((frac < 0.5 ? t : t + 1) % cycle_.T());
  amplitude_ =
      options_.ramp_cycles > 0 ? std::min(1.0, tau / (options_.ramp_cycles * cycle_.T())) : 1.0;
  const auto& a = cycle_.at(t);
  const auto& b = cycle_.at(t + 1);
  for (std::size_t j = 0; j < q.size(); ++j) {
    const double wc = frac < 1e-12 ? a[j] : (1 - frac) * a[j] + frac * b[j];
    q[j] = amplitude_ >= 1.0 ? wc : mean_[j] + amplitude_ * (wc - mean_[j]);
  }
  return q;
}

bool CorrectionStart::update(const CyclePlayer& player) {
  if (player.position() < 0) return false;
  if (during_ramp_) return true;
  if (player.amplitude() < 1.0) return false;
  ++full_cycles_;
  return full_cycles_ >= window_;
}

JointCommand full_stiffness(const JointArray<double>& positions) {
  JointCommand c;
  c.position_rad = positions;
  c.stiffness.fill(1.0);
  return c;
}

namespace {

class OpenLoopController : public CycleController {
 public:
  OpenLoopController(const WalkCycle& cycle, double cycle_s) : player_(cycle, cycle_s) {}
  JointCommand step(const SensorFrame& frame) override {
    return full_stiffness(player_.next(frame));
  }
  int cycle_position() const override { return player_.position(); }

 private:
  CyclePlayer player_;
};

}  // namespace

OpenLoopPolicy::OpenLoopPolicy(WalkCycle cycle, std::string name)
    : cycle_(std::move(cycle)), name_(std::move(name)) {}

std::unique_ptr<CycleController> OpenLoopPolicy::start(double cycle_s) const {
  return std::make_unique<OpenLoopController>(cycle_, cycle_s);
}

}  // namespace gaitcoach::controller
