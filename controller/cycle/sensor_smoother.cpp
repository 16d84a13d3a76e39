#include "controller/cycle/sensor_smoother.hpp"

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

SensorSmoother::SensorSmoother(int window) : window_(window) {
  if (window < 1) throw InputError("sensor smoothing window must be at least 1 control cycle");
  history_.reserve(static_cast<std::size_t>(window));
}

const std::array<double, kSensorChannelCount>& SensorSmoother::add(
    const std::array<double, kSensorChannelCount>& reading) {
  if (history_.size() < static_cast<std::size_t>(window_)) {
    history_.push_back(reading);
  } else {
    history_[next_] = reading;
  }
  next_ = (next_ + 1) % static_cast<std::size_t>(window_);
  // Summed afresh each cycle (window x 16 additions): no drift from a running sum.
  mean_.fill(0.0);
  for (const auto& r : history_) {
    for (std::size_t k = 0; k < mean_.size(); ++k) mean_[k] += r[k];
  }
  for (double& v : mean_) v /= static_cast<double>(history_.size());
  return mean_;
}

std::vector<SensorReading> smoothed_readings(const std::vector<SensorReading>& readings,
                                             int window) {
  SensorSmoother smoother(window);
  std::vector<SensorReading> out;
  out.reserve(readings.size());
  for (const SensorReading& reading : readings) out.push_back(smoother.add(reading));
  return out;
}

int smoothing_window_value(const nlohmann::json& w, const std::string& what) {
  if (!w.is_number_integer() || w.get<long>() < 1 || w.get<long>() > 100000) {
    throw InputError(what + " must be a positive integer (control cycles), got " + w.dump());
  }
  return w.get<int>();
}

int smoothing_window_field(const nlohmann::json& info, const std::string& file) {
  if (!info.contains("smoothing_window")) return SensorSmoother::kDefaultWindow;
  return smoothing_window_value(info["smoothing_window"], file + ": smoothing_window");
}

}  // namespace gaitcoach::controller
