// libFuzzer target for a demonstration directory (make fuzz): demo.json, demonstrations.csv and
// joint_demonstrations.csv, in that order, in one input split at kFileSeparator
// (tests/fuzz/fuzz_input.hpp). load_demo_directory and what `train` asks of a loaded one
// return or throw InputError with one clear line.
#include <cstddef>
#include <cstdint>

#include "controller/demonstration/demonstration_set.hpp"
#include "controller/policy/sensor_joint_policy.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gaitcoach;
  static const std::vector<std::string> names = {"demo.json", "demonstrations.csv",
                                                 "joint_demonstrations.csv"};
  const auto dir = fuzz::scratch_dir("demo");
  fuzz::write_parts(dir, names, fuzz::split_files(data, size, names.size()));
  fuzz::expect_clear_error([&] {
    const auto demo = controller::load_demo_directory(dir);
    if (controller::demonstration_smoothing_window(demo, dir) <= 0) __builtin_trap();
    (void)controller::resolved_cycle_dir(dir, demo);
    (void)controller::median_correction_speed_mm_per_s(demo.demonstrations);
    for (const auto& p : demo.joint_demonstrations) (void)controller::sensor_joint_example(p);
  });
  return 0;
}
