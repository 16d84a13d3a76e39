#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/uses.hpp"
#include "controller/loop/trial_loop.hpp"
#include "sim/sim_robot.hpp"

namespace gaitcoach::cli {
namespace {

// The same command every control cycle: the standing posture held by the servos.
class HoldCommand : public CycleController {
 public:
  explicit HoldCommand(const JointCommand& command) : command_(command) {}
  JointCommand step(const SensorFrame&) override { return command_; }

 private:
  JointCommand command_;
};

int run_stand(const Args& args) {
  const double seconds = args.positive("seconds");
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  const std::unique_ptr<SimulatedRobot> robot_ptr = make_sim_robot(model, config);
  SimulatedRobot& robot = *robot_ptr;

  JointCommand command;
  command.position_rad = SimRobot::standing_posture();
  command.stiffness.fill(1.0);

  const auto cycles = static_cast<long>(std::lround(seconds / robot.cycle_s()));
  // Sensor averages over the last second, once the robot has settled.
  const long average_from =
      std::max(0L, cycles - static_cast<long>(std::lround(1.0 / robot.cycle_s())));
  std::array<double, 3> accel{};
  double fsr_total = 0.0;
  std::array<double, kFsrCount> fsr_kg{};
  // Centres of pressure from the FSRs (both feet, left, right) and of the mass, summed.
  std::array<Eigen::Vector2d, 3> cop_sum{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                         Eigen::Vector2d::Zero()};
  std::array<Eigen::Vector2d, 2> cop_truth_sum{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  Eigen::Vector2d com_sum = Eigen::Vector2d::Zero();
  std::array<int, 2> min_points{1 << 30, 1 << 30};
  // Each joint's error, command minus true angle (RHipYawPitch follows LHipYawPitch's command, as
  // on the robot), summed and squared-summed.
  JointArray<double> error_sum{}, error_sq_sum{};
  long averaged = 0;
  bool fallen = false;
  double fell_at = -1;
  const auto wall_start = std::chrono::steady_clock::now();
  HoldCommand hold(command);
  StopAfterCycles stop(cycles + 1);
  const CycleObserver measure = [&](const LoopCycle& c) {
    const SensorFrame& frame = c.frame;
    if (!fallen && robot.ground_truth().fallen) {
      fallen = true;
      fell_at = frame.time_s;
    }
    if (c.index >= average_from) {
      for (int a = 0; a < 3; ++a)
        accel[static_cast<std::size_t>(a)] += frame.accelerometer_mps2[static_cast<std::size_t>(a)];
      for (double v : frame.fsr_kg) fsr_total += v;
      const auto fsr_at = robot.fsr_world_m();
      std::array<Eigen::Vector2d, 3> moment{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                            Eigen::Vector2d::Zero()};
      std::array<double, 3> load{};
      for (std::size_t i = 0; i < kFsrCount; ++i) {
        fsr_kg[i] += frame.fsr_kg[i];
        const Eigen::Vector2d p = fsr_at[i].head<2>();
        const std::size_t foot = i < 4 ? 1 : 2;
        for (std::size_t g : {std::size_t{0}, foot}) {
          moment[g] += frame.fsr_kg[i] * p;
          load[g] += frame.fsr_kg[i];
        }
      }
      for (std::size_t g = 0; g < 3; ++g) {
        cop_sum[g] += load[g] > 0 ? Eigen::Vector2d(moment[g] / load[g])
                                  : Eigen::Vector2d::Constant(std::nan(""));
      }
      const auto contacts = robot.foot_contacts();
      for (std::size_t f = 0; f < 2; ++f) {
        cop_truth_sum[f] += contacts[f].cop_world_m;
        min_points[f] = std::min(min_points[f], contacts[f].points);
      }
      com_sum += robot.com_world_m().head<2>();
      const GroundTruth now = robot.ground_truth();
      for (const auto& info : joint_table()) {
        const Joint j = info.joint;
        const double commanded = command.position_rad[j == RHipYawPitch ? LHipYawPitch : j];
        const double e = commanded - now.joint_position_rad[j];
        error_sum[j] += e;
        error_sq_sum[j] += e * e;
      }
      ++averaged;
    }
  };
  run_trial_loop(robot, hold, stop, {measure});
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  for (auto& a : accel) a /= static_cast<double>(averaged);
  fsr_total /= static_cast<double>(averaged);
  const double n = static_cast<double>(averaged);
  for (auto& v : fsr_kg) v /= n;
  // The joints' errors over the last second: each joint's mean (signed), the RMS over every
  // joint and sample, and the joint whose mean error is largest.
  nlohmann::ordered_json joint_error = nlohmann::ordered_json::object();
  double sq_total = 0.0;
  double worst_rad = 0.0;
  std::string worst_joint;
  for (const auto& info : joint_table()) {
    const double mean = error_sum[info.joint] / n;
    joint_error[std::string(info.name)] = mean;
    sq_total += error_sq_sum[info.joint];
    if (std::abs(mean) >= std::abs(worst_rad)) {
      worst_rad = mean;
      worst_joint = info.name;
    }
  }
  const double error_rms_rad =
      std::sqrt(sq_total / (n * static_cast<double>(joint_table().size())));
  auto xy = [n](const Eigen::Vector2d& sum) {
    const Eigen::Vector2d m = sum / n;
    return std::isfinite(m.x()) && std::isfinite(m.y())
               ? nlohmann::ordered_json::array({m.x(), m.y()})
               : nlohmann::ordered_json(nullptr);
  };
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
    j["fsr_kg"] = fsr_kg;
    j["cop_m"] = {{"both", xy(cop_sum[0])}, {"left", xy(cop_sum[1])}, {"right", xy(cop_sum[2])}};
    j["com_ground_m"] = xy(com_sum);
    j["contact_cop_m"] = {{"left", xy(cop_truth_sum[0])}, {"right", xy(cop_truth_sum[1])}};
    j["contact_points_min"] = min_points;
    j["sole"] = sole_contact_name(config.sole.contact);
    const nlohmann::json settings = simulator_settings(config);
    for (const auto& [key, value] : settings.items()) j[key] = value;
    j["accelerometer"] = accel;
    j["joint_error_rms_rad"] = error_rms_rad;
    j["joint_error_worst"] = {{"joint", worst_joint}, {"mean_rad", worst_rad}};
    j["joint_error_mean_rad"] = joint_error;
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
              << "  FSR (kg)       L " << fsr_kg[0] << " " << fsr_kg[1] << " " << fsr_kg[2] << " "
              << fsr_kg[3] << "  R " << fsr_kg[4] << " " << fsr_kg[5] << " " << fsr_kg[6] << " "
              << fsr_kg[7] << " (FL FR RL RR, last second)\n"
              << "  joint error    rms " << error_rms_rad << " rad, largest mean " << worst_joint
              << " " << worst_rad << " rad (command - angle, last second)\n"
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
  c.flags = {
      {"seconds", "S", "simulated seconds to stand", "10"},
      {"json", "",
       "print one JSON object: fallen, seconds, torso_height_m, total_mass_kg, "
       "fsr_total_kg, fsr_kg (8, LoLA's order), cop_m (from the FSRs: both feet, left, "
       "right; world x, y), com_ground_m, contact_cop_m (from the contact forces), "
       "contact_points_min (per foot), accelerometer, joint_error_rms_rad, joint_error_worst, "
       "joint_error_mean_rad (per joint: command minus true angle), steps_per_second; "
       "FSR, pressure and joint error figures are over the last second",
       ""}};
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_stand;
  return c;
}

}  // namespace gaitcoach::cli
