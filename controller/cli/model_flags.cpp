#include "controller/cli/model_flags.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "controller/cli/uses.hpp"
#include "robot/error.hpp"
#include "sim/uncertainty.hpp"

namespace gaitcoach::cli {

std::vector<FlagSpec> model_flags() {
  return {
      {"urdf", "FILE", "robot model to load instead of gaitcoach's own Nao (robot/models/nao.urdf)",
       ""},
      {"package-path", "NAME=DIR", "where package://NAME/... in the URDF points", "", true},
      {"collision", "MODE",
       "model: the URDF's own collision geometry (meshes through assimp); primitives: "
       "gaitcoach's boxes and capsules in place of collision meshes",
       "model"},
  };
}

RobotModel load_model(const Args& args) {
  LoadOptions options;
  for (const auto& spec : args.all("package-path")) {
    const auto [name, dir] = parse_package_path(spec);
    options.package_paths[name] = dir;
  }
  options.collision = args.choice("collision", {"model", "primitives"}) == "primitives"
                          ? CollisionMode::kPrimitives
                          : CollisionMode::kModel;
  if (const auto urdf = args.maybe("urdf")) return load_urdf_file(*urdf, options);
  return builtin_nao_model();
}

std::vector<FlagSpec> sim_flags() {
  return {
      {"seed", "N", "seed of every random source in the simulation", "1"},
      {"physics-dt", "S", "physics step in seconds", "0.001"},
      {"control-dt", "S", "control cycle in seconds (0.02 ALMotion, 0.01 DCM, 0.012 LoLA)", "0.02"},
      {"no-noise", "", "switch sensor noise off", ""},
      {"uncertainty", "SPEC",
       "none (a perfect world), default, or a JSON file of uncertainty parameters "
       "(docs/uncertainty.md)",
       "default"},
      {"sole", "MODE",
       "how a sole touches the floor: pads (one under each FSR, the sole box catching the "
       "edges), multipoint (the box's four corners), box-floor (the box on a box floor), corners "
       "(Bullet's default box on plane), legacy (the contact before the soles were mended: two "
       "diagonal corners held by spurious rolling friction) (docs/simulation.md)",
       "pads"},
      {"solver-iterations", "N",
       "Bullet's constraint solver iterations per physics step (MuJoCo keeps its own solver "
       "settings)",
       "10"},
      {"servo-damping", "MODE",
       "explicit (the servo's damping at the step's starting speed, as a PD loop at the "
       "physics rate) or implicit (at the link's end speed: the robot stands still at 2 ms "
       "steps too) (docs/simulation.md)",
       "explicit"},
      {"physics", "ENGINE",
       "the physics engine: bullet, or mujoco (MuJoCo 2.2; docs/simulation.md says where the "
       "two differ)",
       "bullet"},
  };
}

SimConfig sim_config(const Args& args) {
  SimConfig c;
  c.seed = static_cast<std::uint64_t>(args.integer("seed", 0, 2147483647L));
  c.physics_dt_s = args.positive("physics-dt");
  c.control_dt_s = args.positive("control-dt");
  if (c.physics_dt_s > 0.01) throw InputError("--physics-dt must be at most 0.01 s");
  const double ratio = c.control_dt_s / c.physics_dt_s;
  if (ratio < 1 || std::abs(ratio - std::round(ratio)) > 1e-6) {
    throw InputError("--control-dt must be a whole multiple of --physics-dt");
  }
  c.uncertainty = load_uncertainty(args.str("uncertainty"));
  c.noise.enabled = !args.has("no-noise");
  c.sole.contact = parse_sole_contact(args.str("sole"), "--sole");
  c.physics = parse_physics(args.str("physics"), "--physics");
  c.servo.damping = parse_servo_damping(args.str("servo-damping"), "--servo-damping");
  c.solver_iterations = static_cast<int>(args.integer("solver-iterations", 1, 1000));
  return c;
}

nlohmann::json simulator_settings(const SimConfig& config) {
  return {{"physics", physics_name(config.physics)},
          {"physics_dt_s", config.physics_dt_s},
          {"control_dt_s", config.control_dt_s},
          {"servo_damping", servo_damping_name(config.servo.damping)},
          {"solver_iterations", config.solver_iterations}};
}

void apply_recorded_settings(SimConfig& config, const nlohmann::json& recorded,
                             const std::string& where) {
  if (recorded.contains("control_dt_s") && recorded["control_dt_s"].is_number()) {
    config.control_dt_s = recorded["control_dt_s"];
  }
  if (recorded.contains("physics_dt_s") && recorded["physics_dt_s"].is_number()) {
    config.physics_dt_s = recorded["physics_dt_s"];
  }
  config.physics = Physics::kBullet;
  if (recorded.contains("physics")) {
    if (!recorded["physics"].is_string()) {
      throw InputError(where + ": \"physics\" must be an engine's name");
    }
    config.physics = parse_physics(recorded["physics"].get<std::string>(), where + ": \"physics\"");
  }
  if (recorded.contains("solver_iterations") && recorded["solver_iterations"].is_number_integer()) {
    config.solver_iterations = recorded["solver_iterations"];
  }
  config.servo.damping = ServoDamping::kExplicit;
  if (recorded.contains("servo_damping")) {
    if (!recorded["servo_damping"].is_string()) {
      throw InputError(where + ": \"servo_damping\" must be explicit or implicit");
    }
    config.servo.damping = parse_servo_damping(recorded["servo_damping"].get<std::string>(),
                                               where + ": \"servo_damping\"");
  }
}

void add_non_default_settings(nlohmann::ordered_json& canonical, const SimConfig& config) {
  const SimConfig defaults;
  if (config.physics != defaults.physics) canonical["physics"] = physics_name(config.physics);
  if (config.servo.damping != defaults.servo.damping) {
    canonical["servo_damping"] = servo_damping_name(config.servo.damping);
  }
  if (config.solver_iterations != defaults.solver_iterations) {
    canonical["solver_iterations"] = config.solver_iterations;
  }
}

}  // namespace gaitcoach::cli
