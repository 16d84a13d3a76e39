#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// The papers' smooth(): a running mean of each sensor channel over the last `window` control
// cycles (fewer while the first ones come in). The demonstrations record S smoothed this way,
// and the policies smooth their input the same way, so that the two see the same signal.
class SensorSmoother {
 public:
  static constexpr int kDefaultWindow = 5;
  // Throws InputError unless window >= 1.
  explicit SensorSmoother(int window = kDefaultWindow);

  // Adds one reading and returns the mean of the last `window` ones.
  const std::array<double, kSensorChannelCount>& add(
      const std::array<double, kSensorChannelCount>& reading);
  const std::array<double, kSensorChannelCount>& mean() const { return mean_; }
  int window() const { return window_; }
  int count() const { return static_cast<int>(history_.size()); }

 private:
  int window_;
  std::vector<std::array<double, kSensorChannelCount>> history_;  // a ring of up to window_
  std::size_t next_ = 0;
  std::array<double, kSensorChannelCount> mean_{};
};

// Every reading's running mean over `window` readings (control cycles), as a SensorSmoother fed
// them from the first gives it. Throws InputError for a window below 1.
std::vector<SensorReading> smoothed_readings(const std::vector<SensorReading>& readings,
                                             int window);

// A smoothing window as a JSON file records it: a positive integer of control cycles. Throws
// InputError starting with `what` (the file and the key) for anything else.
int smoothing_window_value(const nlohmann::json& window, const std::string& what);

// The window a demo.json or policy.json records as "smoothing_window": kDefaultWindow when the
// file (an older one) has none. Throws InputError naming `file` for one that is not a positive
// integer.
int smoothing_window_field(const nlohmann::json& info, const std::string& file);

}  // namespace gaitcoach::controller
