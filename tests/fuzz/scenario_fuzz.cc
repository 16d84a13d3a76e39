// libFuzzer target for a scenario file of `gaitcoach regress` (YAML, and JSON as YAML; make
// fuzz). The scenario's folder holds a folder `cycle` and a folder `policy` for the paths a seed
// names. parse_scenario returns cells or throws InputError with one clear line.
#include <cstddef>
#include <cstdint>
#include <string>

#include "controller/regress/scenario.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gaitcoach;
  static const std::filesystem::path dir = [] {
    const auto d = fuzz::scratch_dir("scenario");
    std::filesystem::create_directories(d / "cycle");
    std::filesystem::create_directories(d / "policy");
    return d;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::expect_clear_error([&] {
    const auto s = controller::parse_scenario(text, dir / "nightly.yaml");
    for (const auto& cell : s.cells) {
      if (cell.name.empty() || cell.trials <= 0) __builtin_trap();
    }
  });
  return 0;
}
