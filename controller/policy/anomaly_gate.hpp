#pragma once

#include <array>
#include <vector>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/cycle/walk_cycle.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// The RoboCup paper's anomaly detection (Section 2.5): the correction is applied only when some
// gated sensor s leaves mu_s(t) +- K sigma_s(t) of the stable walk's sensor model.
//
// sigma floor, not in the paper (docs/deviations.md, "The sigma floor"): sigma_s(t) taken as at
// least `sigma_floor` (in the channel's units); 0, the default, is the paper's gate.
// kAccelerometerNoiseSigma is the simulated accelerometer's noise sigma (nao-facts.md: variance
// 3.74e-4 (m/s^2)^2), the floor to give for the AccX/AccY gate.
class AnomalyGate {
 public:
  static constexpr double kDefaultK = 3.0;
  static constexpr double kDefaultSigmaFloor = 0.0;
  static constexpr double kAccelerometerNoiseSigma = 0.02;

  // Throws InputError for an empty sensor model, a K that is not positive and finite, a
  // negative or non-finite floor, or no channels.
  explicit AnomalyGate(const SensorModel& model, double K = kDefaultK,
                       std::vector<SensorChannel> channels = {kAccX, kAccY},
                       double sigma_floor = kDefaultSigmaFloor);

  // t is taken mod T. A non-finite reading counts as anomalous.
  bool anomalous(int t, const std::array<double, kSensorChannelCount>& sensors) const;
  // The band of one channel at t, sigma floored: {mu - K sigma, mu + K sigma}.
  std::array<double, 2> band(int t, SensorChannel channel) const;

  int T() const { return static_cast<int>(mean_.size()); }
  double K() const { return K_; }
  const std::vector<SensorChannel>& channels() const { return channels_; }
  double sigma_floor() const { return sigma_floor_; }

 private:
  std::vector<std::array<double, kSensorChannelCount>> mean_;
  std::vector<std::array<double, kSensorChannelCount>> sigma_;
  double K_;
  std::vector<SensorChannel> channels_;
  double sigma_floor_;
};

}  // namespace gaitcoach::controller
