// libFuzzer target for the URDF loader (`--urdf FILE`, through urdfdom; make fuzz): a robot
// model, or InputError with one clear line. Meshes are looked for in the target's scratch folder
// (none there: the primitives of a URDF are what is fuzzed, and a mesh gives a clear error).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "robot/model.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gaitcoach;
  static const std::filesystem::path dir = fuzz::scratch_dir("urdf");
  const std::string xml(reinterpret_cast<const char*>(data), size);
  fuzz::expect_clear_error([&] {
    robot::LoadOptions options;
    options.collision = robot::CollisionMode::kPrimitives;
    const auto model = robot::load_urdf_string(xml, "fuzz.urdf", dir, options);
    if (!std::isfinite(model.total_mass_kg())) __builtin_trap();
    for (const auto& link : model.links) (void)model.link_pose(link.name);
  });
  return 0;
}
