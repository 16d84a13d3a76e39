// libFuzzer target for a baseline file of `gaitcoach regress --baseline FILE` (a regress.json;
// make fuzz): read_regress_json returns its cells or throws InputError with one clear line.
#include <cstddef>
#include <cstdint>
#include <string>

#include "controller/regress/regress_json.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gaitcoach;
  static const std::vector<std::string> names = {"regress.json"};
  const auto dir = fuzz::scratch_dir("baseline");
  fuzz::write_parts(dir, names,
                    {fuzz::FilePart{true, std::string(reinterpret_cast<const char*>(data), size)}});
  fuzz::expect_clear_error([&] { (void)controller::read_regress_json(dir); });
  return 0;
}
