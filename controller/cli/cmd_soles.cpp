#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "controller/capture/walk_trials.hpp"
#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/uses.hpp"
#include "controller/walk/walk_engine.hpp"
#include "reports/figures.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/staging_dir.hpp"
#include "sim/sim_robot.hpp"

namespace gaitcoach::cli {
namespace {

constexpr double kGravity = 9.81;

// One control cycle of a foot as the floor and the FSRs see it, in the sole's frame.
struct FootSample {
  double force_n = 0.0;
  Eigen::Vector2d cop_contact_m = Eigen::Vector2d::Constant(std::nan(""));
  Eigen::Vector2d cop_fsr_m = Eigen::Vector2d::Constant(std::nan(""));
};

struct CycleSample {
  double time_s = 0.0;
  std::array<FootSample, 2> feet;
};

// The point in the sole frame of a world (x, y) on the floor under it.
Eigen::Vector2d in_sole(const Eigen::Isometry3d& sole, const Eigen::Vector2d& p_world) {
  const Eigen::Vector3d on_floor(p_world.x(), p_world.y(), sole.translation().z());
  return (sole.inverse() * on_floor).head<2>();
}

// Forwards to a SimRobot and keeps, after every read, what each foot's contact looked like.
class ContactRecorder : public ObservedRobot {
 public:
  explicit ContactRecorder(SimRobot& robot) : robot_(robot) {}
  SensorFrame read() override {
    const SensorFrame frame = robot_.read();
    CycleSample sample;
    sample.time_s = frame.time_s;
    const auto contacts = robot_.foot_contacts();
    const auto soles = robot_.sole_poses_world();
    const auto fsr_at = robot_.fsr_world_m();
    for (std::size_t f = 0; f < 2; ++f) {
      FootSample& s = sample.feet[f];
      s.force_n = contacts[f].force_n;
      if (contacts[f].force_n > 0) s.cop_contact_m = in_sole(soles[f], contacts[f].cop_world_m);
      double load = 0.0;
      Eigen::Vector2d moment = Eigen::Vector2d::Zero();
      for (std::size_t k = 0; k < 4; ++k) {
        load += frame.fsr_kg[4 * f + k];
        moment += frame.fsr_kg[4 * f + k] * fsr_at[4 * f + k].head<2>();
      }
      if (load > 0) s.cop_fsr_m = in_sole(soles[f], moment / load);
    }
    samples.push_back(sample);
    return frame;
  }
  void write(const JointCommand& command) override { robot_.write(command); }
  double cycle_s() const override { return robot_.cycle_s(); }
  Observation observe() const override { return robot_.observe(); }

  std::vector<CycleSample> samples;

 private:
  SimRobot& robot_;
};

struct Standing {
  bool fallen = false;
  std::array<double, kFsrCount> fsr_kg{};
  double min_fsr_share = 0.0;  // the least-loaded FSR's share of its foot's load
  double cop_com_mm = 0.0;     // both feet's FSR centre of pressure from the mass's projection
  std::array<int, 2> contact_points_min{};
  double torso_height_m = 0.0;
  double steps_per_second = 0.0;
};

Standing stand(const RobotModel& model, const SimConfig& config, double seconds) {
  SimRobot robot(model, config);
  JointCommand command;
  command.position_rad = SimRobot::standing_posture();
  command.stiffness.fill(1.0);
  const auto cycles = static_cast<long>(std::lround(seconds / robot.cycle_s()));
  const long average_from =
      std::max(0L, cycles - static_cast<long>(std::lround(1.0 / robot.cycle_s())));
  Standing out;
  out.contact_points_min = {1 << 30, 1 << 30};
  Eigen::Vector2d cop_sum = Eigen::Vector2d::Zero(), com_sum = Eigen::Vector2d::Zero();
  long averaged = 0;
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k <= cycles; ++k) {
    const SensorFrame frame = robot.read();
    robot.write(command);
    out.fallen = out.fallen || robot.ground_truth().fallen;
    if (k < average_from) continue;
    const auto fsr_at = robot.fsr_world_m();
    double load = 0.0;
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      out.fsr_kg[i] += frame.fsr_kg[i];
      load += frame.fsr_kg[i];
      moment += frame.fsr_kg[i] * fsr_at[i].head<2>();
    }
    if (load > 0) cop_sum += moment / load;
    com_sum += robot.com_world_m().head<2>();
    const auto contacts = robot.foot_contacts();
    for (std::size_t f = 0; f < 2; ++f) {
      out.contact_points_min[f] = std::min(out.contact_points_min[f], contacts[f].points);
    }
    ++averaged;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (auto& v : out.fsr_kg) v /= static_cast<double>(averaged);
  out.min_fsr_share = 1.0;
  for (std::size_t f = 0; f < 2; ++f) {
    double foot = 0.0;
    for (std::size_t k = 0; k < 4; ++k) foot += out.fsr_kg[4 * f + k];
    for (std::size_t k = 0; k < 4; ++k) {
      out.min_fsr_share =
          std::min(out.min_fsr_share, foot > 0 ? out.fsr_kg[4 * f + k] / foot : 0.0);
    }
  }
  out.cop_com_mm = 1000.0 * ((cop_sum - com_sum) / static_cast<double>(averaged)).norm();
  out.torso_height_m = robot.ground_truth().torso_position_m.z();
  out.steps_per_second = static_cast<double>(robot.physics_steps()) / std::max(wall_s, 1e-9);
  return out;
}

// A stance phase of one foot: from heel strike (its first loaded cycle after a swing) to
// toe-off (its last loaded cycle before the next swing), whatever brief lift-offs lie between.
struct Stance {
  std::size_t begin = 0, end = 0;  // [begin, end)
};

// The left foot's stance phase nearest the middle of the walk, a step of steady walking. A swing
// is at least `swing_cycles` cycles in a row with the foot's load at most `threshold_n`.
std::optional<Stance> middle_stance(const std::vector<CycleSample>& samples, double threshold_n,
                                    std::size_t swing_cycles) {
  std::vector<std::pair<std::size_t, std::size_t>> swings;  // [first, last] unloaded cycles
  std::size_t run = 0;
  for (std::size_t i = 0; i <= samples.size(); ++i) {
    const bool unloaded = i < samples.size() && samples[i].feet[0].force_n <= threshold_n;
    if (unloaded) {
      ++run;
      continue;
    }
    if (run >= swing_cycles) swings.emplace_back(i - run, i - 1);
    run = 0;
  }
  std::vector<Stance> stances;
  for (std::size_t k = 0; k + 1 < swings.size(); ++k) {
    stances.push_back({swings[k].second + 1, swings[k + 1].first});
  }
  if (stances.empty()) return std::nullopt;
  return stances[stances.size() / 2];
}

struct Walking {
  bool fell = false;
  double distance_m = 0.0;
  double steps_per_second = 0.0;
  std::optional<Stance> stance;
  std::vector<CycleSample> samples;
};

Walking walk(const RobotModel& model, const SimConfig& config, const WalkEngineOptions& options,
             double distance_m) {
  SimRobot robot(model, config);
  ContactRecorder recorder(robot);
  auto engine = make_walk_engine(options);
  WalkTrialSpec spec;
  spec.engine = options;
  spec.distance_m = distance_m;
  spec.record = false;
  const auto start = std::chrono::steady_clock::now();
  const WalkTrialOutcome outcome = run_walk_trial(recorder, *engine, spec, config.seed);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Walking out;
  out.fell = outcome.fell;
  out.distance_m = outcome.distance_m;
  out.steps_per_second = static_cast<double>(robot.physics_steps()) / std::max(wall_s, 1e-9);
  // Unloaded: under 2 % of the weight; a swing lasts at least 0.1 s.
  out.stance = middle_stance(recorder.samples, 0.02 * robot.total_mass_kg() * kGravity,
                             static_cast<std::size_t>(std::lround(0.1 / robot.cycle_s())));
  out.samples = std::move(recorder.samples);
  return out;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

int run_soles(const Args& args) {
  std::vector<SoleContact> modes;
  {
    std::stringstream list(args.str("modes"));
    std::string name;
    while (std::getline(list, name, ',')) {
      const SoleContact c = parse_sole_contact(name, "--modes");
      if (std::find(modes.begin(), modes.end(), c) != modes.end()) {
        throw InputError("--modes: '" + name + "' is given twice");
      }
      modes.push_back(c);
    }
    if (modes.empty()) throw InputError("--modes: give at least one sole contact");
  }
  const double seconds = args.positive("seconds");
  const double distance_m = args.positive("distance");
  const std::filesystem::path out_dir = args.str("out");
  const RobotModel model = load_model(args);
  const SimConfig base = sim_config(args);
  if (base.physics != Physics::kBullet) {
    throw InputError(
        "gaitcoach soles: --physics: the sole contact modes compared here are "
        "Bullet's; MuJoCo has one contact (docs/simulation.md)");
  }
  WalkEngineOptions engine;
  engine.engine = "zmp";
  engine.speed_mps = args.positive("speed");
  engine.cycle_s = base.control_dt_s;
  make_walk_engine(engine);  // refuse a bad speed before simulating

  nlohmann::ordered_json report = {
      {"model", model.source},
      {"uncertainty", args.str("uncertainty")},
      {"seed", base.seed},
      {"stand_seconds", seconds},
      {"walk", {{"engine", "zmp"}, {"speed_mps", engine.speed_mps}, {"distance_m", distance_m}}},
      {"modes", nlohmann::ordered_json::array()}};
  std::string csv = "sole,panel,series,t_s,value_mm\n";
  std::string stand_csv = "sole,fsr,load_kg\n";
  std::string walk_csv =
      "sole,t_s,left_force_n,right_force_n,left_cop_x_mm,left_cop_y_mm,left_fsr_cop_x_mm,"
      "left_fsr_cop_y_mm\n";
  auto step_figure = std::make_unique<plot::Figure>(
      "Centre of pressure under the left foot through one step (ZMP walk)", 1100, 820, 2, 1);
  plot::Axes& along = step_figure->axes(0);
  plot::Axes& across = step_figure->axes(1);
  along.set_title("along the foot (x in the sole frame; FSR rows at -30 and +70 mm)");
  along.set_x_label("time since heel strike (s)");
  along.set_y_label("x (mm)");
  across.set_title("across the foot (y in the sole frame)");
  across.set_x_label("time since heel strike (s)");
  across.set_y_label("y (mm)");
  auto stand_figure =
      std::make_unique<plot::Figure>("FSR loads standing (mean over the last second)", 1000, 560);
  plot::Axes& fsr_ax = stand_figure->axes();
  fsr_ax.set_x_label("FSR: 0-3 left FL FR RL RR, 4-7 right FL FR RL RR");
  fsr_ax.set_y_label("load (kg)");
  fsr_ax.set_y_limits(0.0, std::nullopt);

  std::cout << std::left << std::setw(12) << "sole" << std::right << std::setw(10) << "min FSR"
            << std::setw(12) << "COP-COM mm" << std::setw(10) << "points" << std::setw(12)
            << "stand st/s" << std::setw(12) << "walk st/s" << std::setw(10) << "walked m"
            << std::setw(12) << "COP travel"
            << "\n";
  for (std::size_t m = 0; m < modes.size(); ++m) {
    SimConfig config = base;
    config.sole.contact = modes[m];
    const std::string name = sole_contact_name(modes[m]);
    const Standing s = stand(model, config, seconds);
    const Walking w = walk(model, config, engine, distance_m);
    nlohmann::ordered_json mode = {{"sole", name},
                                   {"standing",
                                    {{"fallen", s.fallen},
                                     {"fsr_kg", s.fsr_kg},
                                     {"min_fsr_share", s.min_fsr_share},
                                     {"cop_com_distance_mm", s.cop_com_mm},
                                     {"contact_points_min", s.contact_points_min},
                                     {"torso_height_m", s.torso_height_m},
                                     {"steps_per_second", s.steps_per_second}}},
                                   {"walking",
                                    {{"fell", w.fell},
                                     {"distance_m", w.distance_m},
                                     {"steps_per_second", w.steps_per_second}}}};
    std::vector<double> idx, kg;
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      idx.push_back(static_cast<double>(i));
      kg.push_back(s.fsr_kg[i]);
      stand_csv += name + "," + std::to_string(i) + "," + fixed(s.fsr_kg[i], 4) + "\n";
    }
    plot::LineStyle fsr_line;
    fsr_line.color = plot::palette_color(m);
    fsr_line.marker = plot::Marker::kCircle;
    fsr_line.thickness_px = 1;
    fsr_ax.line(name, idx, kg, fsr_line);
    for (const CycleSample& c : w.samples) {
      const FootSample& l = c.feet[0];
      walk_csv += name + "," + fixed(c.time_s, 3) + "," + fixed(l.force_n, 2) + "," +
                  fixed(c.feet[1].force_n, 2) + "," + fixed(1000 * l.cop_contact_m.x(), 2) + "," +
                  fixed(1000 * l.cop_contact_m.y(), 2) + "," + fixed(1000 * l.cop_fsr_m.x(), 2) +
                  "," + fixed(1000 * l.cop_fsr_m.y(), 2) + "\n";
    }
    double travel_mm = std::nan("");
    if (w.stance) {
      std::vector<double> t, x_contact, y_contact, x_fsr, y_fsr;
      const double t0 = w.samples[w.stance->begin].time_s;
      for (std::size_t i = w.stance->begin; i < w.stance->end; ++i) {
        const FootSample& f = w.samples[i].feet[0];
        // Brief lift-offs within the stance have no centre of pressure.
        if (!std::isfinite(f.cop_contact_m.x()) || !std::isfinite(f.cop_fsr_m.x())) continue;
        t.push_back(w.samples[i].time_s - t0);
        x_contact.push_back(1000.0 * f.cop_contact_m.x());
        y_contact.push_back(1000.0 * f.cop_contact_m.y());
        x_fsr.push_back(1000.0 * f.cop_fsr_m.x());
        y_fsr.push_back(1000.0 * f.cop_fsr_m.y());
      }
      if (!t.empty()) {
        const auto [lo, hi] = std::minmax_element(x_contact.begin(), x_contact.end());
        travel_mm = *hi - *lo;
        plot::LineStyle solid, dashed;
        solid.color = dashed.color = plot::palette_color(m);
        dashed.dashed = true;
        along.line(name + " contact", t, x_contact, solid);
        along.line(name + " FSR", t, x_fsr, dashed);
        across.line(name + " contact", t, y_contact, solid);
        across.line(name + " FSR", t, y_fsr, dashed);
        for (std::size_t i = 0; i < t.size(); ++i) {
          csv += name + ",x,contact," + fixed(t[i], 3) + "," + fixed(x_contact[i], 2) + "\n";
          csv += name + ",x,fsr," + fixed(t[i], 3) + "," + fixed(x_fsr[i], 2) + "\n";
          csv += name + ",y,contact," + fixed(t[i], 3) + "," + fixed(y_contact[i], 2) + "\n";
          csv += name + ",y,fsr," + fixed(t[i], 3) + "," + fixed(y_fsr[i], 2) + "\n";
        }
        mode["walking"]["stance_s"] = t.back() - t.front();
        mode["walking"]["cop_travel_x_mm"] = travel_mm;
      }
    }
    report["modes"].push_back(mode);
    std::cout << std::left << std::setw(12) << name << std::right << std::setw(10)
              << fixed(s.min_fsr_share, 3) << std::setw(12) << fixed(s.cop_com_mm, 1)
              << std::setw(10)
              << (std::to_string(s.contact_points_min[0]) + "+" +
                  std::to_string(s.contact_points_min[1]))
              << std::setw(12) << fixed(s.steps_per_second, 0) << std::setw(12)
              << fixed(w.steps_per_second, 0) << std::setw(10) << fixed(w.distance_m, 2)
              << std::setw(12) << (std::isfinite(travel_mm) ? fixed(travel_mm, 1) : "-") << "\n";
  }

  StagingDir staging(out_dir);
  write_file_atomic(staging.path() / "soles.json", report.dump(2) + "\n");
  write_file_atomic(staging.path() / "soles_walk.csv", walk_csv);
  FigureData step_data{std::move(step_figure), csv};
  FigureData stand_data{std::move(stand_figure), stand_csv};
  write_figure(step_data, staging.path() / "soles_step.png");
  write_figure(stand_data, staging.path() / "soles_standing.png");
  staging.commit();
  std::cout << "wrote " << (out_dir / "soles.json").string() << ", soles_step.png, "
            << "soles_standing.png\n";
  return 0;
}

}  // namespace

Command soles_command() {
  Command c;
  c.name = "soles";
  c.summary = "compare the ways a sole can touch the floor: standing FSRs, a step's pressure";
  c.usage =
      "[--modes pads,multipoint,box-floor,corners] [--seconds S] [--speed V] [--distance D] "
      "--out DIR";
  c.description =
      "For each sole contact: stands the Nao for S seconds and reports each FSR's mean load over\n"
      "the last second, the least-loaded FSR's share of its foot, how far the FSRs' centre of\n"
      "pressure lies from the ground projection of the centre of mass, the fewest contact points\n"
      "per foot and the physics steps per second; then walks D metres with the ZMP engine and\n"
      "plots the centre of pressure under the left foot through one stance phase (heel strike\n"
      "to toe-off), from the contact forces and from the FSRs. Writes soles.json,\n"
      "soles_step.png (+ .csv) and soles_standing.png (+ .csv) in DIR.";
  c.flags = {
      {"modes", "LIST", "sole contacts to compare (pads, multipoint, box-floor, corners)",
       "pads,multipoint,box-floor,corners"},
      {"seconds", "S", "simulated seconds to stand", "10"},
      {"speed", "V", "walking speed of the ZMP engine (m/s)", "0.1"},
      {"distance", "D", "metres to walk", "1"},
      {"out", "DIR", "output folder", ""},
  };
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_soles;
  return c;
}

}  // namespace gaitcoach::cli
