// libFuzzer target for a policy directory (make fuzz): policy.json, demonstrations.csv and
// sensor_joint.json, in that order, in one input split at kFileSeparator
// (tests/fuzz/fuzz_input.hpp). Loading the LWR policy, its options and the sensor-joint model,
// and querying what was loaded, return or throw InputError with one clear line.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "controller/policy/lwr_policy.hpp"
#include "controller/policy/sensor_joint_policy.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gaitcoach;
  static const std::vector<std::string> names = {"policy.json", "demonstrations.csv",
                                                 "sensor_joint.json"};
  const auto dir = fuzz::scratch_dir("policy");
  fuzz::write_parts(dir, names, fuzz::split_files(data, size, names.size()));
  fuzz::expect_clear_error([&] {
    const auto policy = controller::load_policy_directory(dir);
    // A loaded policy answers every position of its cycle with a finite correction.
    for (int t = 0; t < policy.T() && t < 64; ++t) {
      static constexpr std::array<std::array<double, 2>, 2> kReadings{{{0.0, 0.0}, {1.5, -2.0}}};
      for (const auto& s : kReadings) {
        const auto c = policy.correction(t, s);
        const auto l = policy.linear_correction(t, s);
        for (double v : {c.left_x_mm, c.left_y_mm, c.right_x_mm, c.right_y_mm, l.left_x_mm,
                         l.left_y_mm, l.right_x_mm, l.right_y_mm})
          if (!std::isfinite(v)) __builtin_trap();
      }
    }
  });
  fuzz::expect_clear_error([&] {
    if (controller::policy_smoothing_window(dir) <= 0) __builtin_trap();
  });
  fuzz::expect_clear_error([&] {
    if (!(controller::policy_correction_speed_mm_per_s(dir) > 0)) __builtin_trap();
  });
  fuzz::expect_clear_error([&] { (void)controller::load_sensor_joint_model(dir / names[2]); });
  return 0;
}
