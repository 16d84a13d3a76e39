#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "sim/sim_robot.hpp"

namespace gaitcoach::cli {
namespace {

int run_stand(const Args& args) {
  const double seconds = args.positive("seconds");
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  SimRobot robot(model, config);

  JointCommand command;
  command.position_rad = SimRobot::standing_posture();
  command.stiffness.fill(1.0);

  const auto cycles = static_cast<long>(std::lround(seconds / robot.cycle_s()));
  // Sensor averages over the last second, once the robot has settled.
  const long average_from =
      std::max(0L, cycles - static_cast<long>(std::lround(1.0 / robot.cycle_s())));
  std::array<double, 3> accel{};
  double fsr_total = 0.0;
  long averaged = 0;
  bool fallen = false;
  double fell_at = -1;
  const auto wall_start = std::chrono::steady_clock::now();
  for (long k = 0; k <= cycles; ++k) {
    const SensorFrame frame = robot.read();
    robot.write(command);
    if (!fallen && robot.ground_truth().fallen) {
      fallen = true;
      fell_at = frame.time_s;
    }
    if (k >= average_from) {
      for (int a = 0; a < 3; ++a)
        accel[static_cast<std::size_t>(a)] += frame.accelerometer_mps2[static_cast<std::size_t>(a)];
      for (double v : frame.fsr_kg) fsr_total += v;
      ++averaged;
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  for (auto& a : accel) a /= static_cast<double>(averaged);
  fsr_total /= static_cast<double>(averaged);
  const GroundTruth truth = robot.ground_truth();
  const double steps_per_second =
      static_cast<double>(robot.physics_steps()) / std::max(wall_s, 1e-9);

  if (args.has("json")) {
    nlohmann::ordered_json j;
    j["fallen"] = fallen;
    j["seconds"] = truth.time_s;
    j["fell_at_s"] = fallen ? nlohmann::ordered_json(fell_at) : nlohmann::ordered_json(nullptr);
    j["torso_height_m"] = truth.torso_position_m.z();
    j["total_mass_kg"] = robot.total_mass_kg();
    j["fsr_total_kg"] = fsr_total;
    j["accelerometer"] = accel;
    j["steps_per_second"] = steps_per_second;
    j["real_time_factor"] = truth.time_s / std::max(wall_s, 1e-9);
    j["model"] = model.source;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << (fallen ? "FELL" : "stood") << " for " << truth.time_s << " s"
              << (fallen ? " (fell at " + std::to_string(fell_at) + " s)" : std::string()) << "\n"
              << "  torso height   " << truth.torso_position_m.z() << " m\n"
              << "  total mass     " << robot.total_mass_kg() << " kg\n"
              << "  FSR total      " << fsr_total << " kg (last second)\n"
              << "  accelerometer  " << accel[0] << " " << accel[1] << " " << accel[2]
              << " m/s^2 (last second)\n"
              << "  speed          " << steps_per_second << " physics steps/s, real-time factor "
              << truth.time_s / std::max(wall_s, 1e-9) << "\n";
  }
  return fallen ? 1 : 0;
}

}  // namespace

Command stand_command() {
  Command c;
  c.name = "stand";
  c.summary = "stand the simulated Nao on carpet and report how it stands";
  c.usage =
      "--seconds S [--urdf FILE] [--package-path NAME=DIR]... [--collision MODE] [--seed N] "
      "[--json]";
  c.description =
      "Puts the Nao in a slightly bent-knee posture on the carpet floor and holds it with its\n"
      "servos. Exits 0 when it stood the whole time, 1 when it fell.";
  c.flags = {{"seconds", "S", "simulated seconds to stand", "10"},
             {"json", "",
              "print one JSON object: fallen, seconds, torso_height_m, total_mass_kg, "
              "fsr_total_kg, accelerometer, steps_per_second",
              ""}};
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_stand;
  return c;
}

}  // namespace gaitcoach::cli
