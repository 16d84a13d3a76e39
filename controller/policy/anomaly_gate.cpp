#include "controller/policy/anomaly_gate.hpp"

#include <algorithm>
#include <cmath>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

AnomalyGate::AnomalyGate(const SensorModel& model, double K, std::vector<SensorChannel> channels,
                         double sigma_floor)
    : mean_(model.mean),
      sigma_(model.sigma),
      K_(K),
      channels_(std::move(channels)),
      sigma_floor_(sigma_floor) {
  if (model.T() == 0 || model.sigma.size() != model.mean.size()) {
    throw InputError(
        "anomaly gate: the sensor model is empty or its mean and sigma differ in length");
  }
  if (!(K > 0) || !std::isfinite(K)) throw InputError("anomaly gate: K must be positive");
  if (!(sigma_floor >= 0) || !std::isfinite(sigma_floor)) {
    throw InputError("anomaly gate: the sigma floor must be a non-negative number");
  }
  if (channels_.empty()) throw InputError("anomaly gate: no sensor channels to gate");
  for (SensorChannel c : channels_) {
    if (c < 0 || c >= kSensorChannelCount) throw InputError("anomaly gate: unknown sensor channel");
  }
}

std::array<double, 2> AnomalyGate::band(int t, SensorChannel c) const {
  const std::size_t i = static_cast<std::size_t>(((t % T()) + T()) % T());
  const double mu = mean_[i][static_cast<std::size_t>(c)];
  const double sigma = std::max(sigma_[i][static_cast<std::size_t>(c)], sigma_floor_);
  return {mu - K_ * sigma, mu + K_ * sigma};
}

bool AnomalyGate::anomalous(int t, const std::array<double, kSensorChannelCount>& sensors) const {
  for (SensorChannel c : channels_) {
    const auto [lo, hi] = band(t, c);
    const double s = sensors[static_cast<std::size_t>(c)];
    if (!(lo <= s && s <= hi)) return true;
  }
  return false;
}

}  // namespace gaitcoach::controller
