// libFuzzer target for a cycle directory (make fuzz): cycle.json, walk_cycle.csv,
// sensor_model.csv and smoothed_sensor_model.csv, in that order, in one input split at
// kFileSeparator (tests/fuzz/fuzz_input.hpp). Whatever the files hold, load_cycle_directory
// returns a cycle every command can use or throws InputError with one clear line.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "controller/cycle/walk_cycle.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gaitcoach;
  static const std::vector<std::string> names = {"cycle.json", "walk_cycle.csv", "sensor_model.csv",
                                                 "smoothed_sensor_model.csv"};
  const auto dir = fuzz::scratch_dir("cycle");
  fuzz::write_parts(dir, names, fuzz::split_files(data, size, names.size()));
  fuzz::expect_clear_error([&] {
    const auto c = controller::load_cycle_directory(dir);
    // What a loaded cycle promises its users: T commands, a positive timestep, a model per t.
    if (c.cycle.T() <= 0 || !(c.cycle.timestep_s > 0) || !std::isfinite(c.cycle.duration_s()) ||
        c.sensors.T() != c.cycle.T() || c.sensors.sigma.size() != c.sensors.mean.size())
      __builtin_trap();
    for (int t = 0; t < c.cycle.T(); ++t) {
      for (double q : c.cycle.at(t))
        if (!std::isfinite(q)) __builtin_trap();
    }
  });
  return 0;
}
