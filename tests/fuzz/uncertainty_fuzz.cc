// libFuzzer target for an uncertainty file (`--uncertainty FILE`, make fuzz): load_uncertainty
// gives a configuration that validates, or throws InputError with one clear line.
#include <cstddef>
#include <cstdint>

#include "sim/uncertainty.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gaitcoach;
  static const std::vector<std::string> names = {"uncertainty.json"};
  const auto dir = fuzz::scratch_dir("uncertainty");
  fuzz::write_parts(dir, names,
                    {fuzz::FilePart{true, std::string(reinterpret_cast<const char*>(data), size)}});
  fuzz::expect_clear_error([&] {
    const auto config = sim::load_uncertainty((dir / names[0]).string());
    sim::validate_uncertainty(config, "fuzz");  // what was loaded is in range
    // and reads back to itself
    const auto text = sim::uncertainty_json(config);
    fuzz::write_parts(dir, names, {fuzz::FilePart{true, text}});
    if (sim::uncertainty_json(sim::load_uncertainty((dir / names[0]).string())) != text)
      __builtin_trap();
  });
  return 0;
}
