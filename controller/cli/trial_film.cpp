#include "controller/cli/trial_film.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "controller/cli/model_flags.hpp"
#include "controller/cli/uses.hpp"
#include "controller/cycle/walk_cycle.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/policy/policy_factory.hpp"
#include "reports/evaluation_io.hpp"
#include "robot/error.hpp"
#include "sim/sim_robot.hpp"
#include "sim/uncertainty.hpp"

namespace gaitcoach::cli {
namespace {

namespace fs = std::filesystem;

// Left blue, right orange (the Okabe-Ito pair), torso and head light grey: the two legs stay
// apart in every view.
cv::Scalar part_color(const std::string& link) {
  const bool left = (!link.empty() && link[0] == 'L') || link.rfind("l_", 0) == 0;
  const bool right = (!link.empty() && link[0] == 'R') || link.rfind("r_", 0) == 0;
  const bool foot = link.find("ankle") != std::string::npos ||
                    link.find("Ankle") != std::string::npos ||
                    link.find("sole") != std::string::npos;
  if (left) return foot ? cv::Scalar(150, 90, 20) : cv::Scalar(220, 150, 60);
  if (right) return foot ? cv::Scalar(20, 90, 170) : cv::Scalar(60, 150, 235);
  if (link.find("Head") != std::string::npos) return {235, 235, 235};
  return {205, 200, 195};
}

// The robot's trial as the evaluation ran it, with every control cycle passed to `on_cycle`
// after the world has stepped: the camera of the film.
class FilmedRobot : public ObservedRobot {
 public:
  FilmedRobot(SimulatedRobot& sim, std::function<void(long, const SimulatedRobot&)> on_cycle)
      : sim_(sim), on_cycle_(std::move(on_cycle)) {}
  SensorFrame read() override {
    SensorFrame f = sim_.read();
    on_cycle_(cycle_++, sim_);
    return f;
  }
  void write(const JointCommand& command) override { sim_.write(command); }
  double cycle_s() const override { return sim_.cycle_s(); }
  Observation observe() const override { return sim_.observe(); }

 private:
  SimulatedRobot& sim_;
  std::function<void(long, const SimulatedRobot&)> on_cycle_;
  long cycle_ = 0;
};

fs::path find_cycle_dir(const fs::path& evaluation_dir, const std::string& recorded) {
  if (recorded.empty()) {
    throw InputError((evaluation_dir / "evaluation.json").string() +
                     ": no \"cycle\" directory recorded");
  }
  const fs::path p(recorded);
  std::vector<fs::path> candidates{p};
  if (p.is_relative()) {
    candidates.push_back(evaluation_dir / p);
    // A pipeline run writes evaluations/LABEL next to cycles/NAME.
    candidates.push_back(evaluation_dir.parent_path().parent_path() / "cycles" / p.filename());
  } else {
    candidates.push_back(evaluation_dir.parent_path().parent_path() / "cycles" / p.filename());
  }
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c / "walk_cycle.csv")) return c;
  }
  throw InputError((evaluation_dir / "evaluation.json").string() + ": its cycle directory '" +
                   recorded + "' cannot be found (looked also under the run's cycles/)");
}

render::Shape shape_of(const CollisionShape& c, const Eigen::Isometry3d& link_pose) {
  render::Shape s;
  s.pose = link_pose * c.origin;
  switch (c.kind) {
    case CollisionShape::Kind::kBox:
      s.kind = render::Shape::Kind::kBox;
      s.box_size_m = c.box_size_m;
      break;
    case CollisionShape::Kind::kSphere:
      s.kind = render::Shape::Kind::kSphere;
      s.radius_m = c.radius_m;
      break;
    case CollisionShape::Kind::kCapsule:
      s.kind = render::Shape::Kind::kCapsule;
      s.radius_m = c.radius_m;
      s.length_m = c.length_m;
      break;
    case CollisionShape::Kind::kCylinder:
      s.kind = render::Shape::Kind::kCylinder;
      s.radius_m = c.radius_m;
      s.length_m = c.length_m;
      break;
    case CollisionShape::Kind::kConvexHull: {
      // A mesh is drawn as its bounding box in the link frame.
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
      for (const auto& p : c.hull_points_m) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      s.kind = render::Shape::Kind::kBox;
      if (c.hull_points_m.empty()) {
        lo = hi = Eigen::Vector3d::Zero();
      }
      s.box_size_m = hi - lo;
      s.pose = link_pose * c.origin * Eigen::Translation3d((lo + hi) / 2.0);
      break;
    }
  }
  return s;
}

}  // namespace

std::vector<render::Shape> robot_shapes(
    const RobotModel& model, const std::vector<std::pair<std::string, Eigen::Isometry3d>>& poses) {
  std::vector<render::Shape> shapes;
  for (const auto& [name, pose] : poses) {
    const auto index = model.find_link(name);
    if (!index) continue;
    for (const auto& c : model.links[static_cast<std::size_t>(*index)].collisions) {
      render::Shape s = shape_of(c, pose);
      s.color = part_color(name);
      shapes.push_back(s);
    }
  }
  return shapes;
}

TrialFilm film_trial(const fs::path& evaluation_dir, int index, const RobotModel& model,
                     const SimConfig& base_config, const TrialFilmOptions& options) {
  const fs::path json_path = evaluation_dir / "evaluation.json";
  const Evaluation evaluation = read_evaluation(evaluation_dir);
  if (evaluation.trials.empty())
    throw InputError(json_path.string() + ": the evaluation has no trials");
  if (index < 0 || index >= static_cast<int>(evaluation.trials.size())) {
    throw InputError("--index " + std::to_string(index) +
                     " is out of range: " + json_path.string() + " holds trials 0 to " +
                     std::to_string(evaluation.trials.size() - 1));
  }
  if (options.every_cycles < 1) throw InputError("--every must be at least 1");
  nlohmann::json extra;
  {
    std::ifstream in(json_path);
    extra = nlohmann::json::parse(in, nullptr, false);
  }
  SimConfig config = base_config;
  if (extra.is_object()) apply_recorded_settings(config, extra, json_path.string());
  if (!evaluation.uncertainty.empty())
    config.uncertainty = load_uncertainty(evaluation.uncertainty);

  const fs::path cycle_dir = find_cycle_dir(evaluation_dir, evaluation.cycle);
  const CycleDirectory cycle = load_cycle_directory(cycle_dir);
  std::optional<fs::path> policy_dir = options.policy_dir;
  if (!policy_dir && extra.is_object() && extra.contains("policy_dir") &&
      extra["policy_dir"].is_string() && !extra["policy_dir"].get<std::string>().empty()) {
    policy_dir = extra["policy_dir"].get<std::string>();
  }
  const auto policy = make_policy(evaluation.policy, cycle, policy_dir);

  TrialFilm out;
  out.policy = evaluation.policy;
  out.cycle_dir = cycle_dir;
  const TrialResult& recorded = evaluation.trials[static_cast<std::size_t>(index)];
  out.seed = recorded.seed;
  out.recorded_distance_cm = recorded.distance_cm;
  config.seed = recorded.seed;

  const std::unique_ptr<SimulatedRobot> sim_ptr = make_sim_robot(model, config);
  SimulatedRobot& sim = *sim_ptr;
  const Eigen::Vector3d start = sim.observe().torso_position_m;
  const int video_every =
      options.video_every > 0
          ? options.video_every
          : std::max(1, static_cast<int>(std::lround(0.04 / config.control_dt_s)));
  std::unique_ptr<film::VideoFile> video;
  const film::FrameStyle& vs = options.video_style;
  if (options.video) {
    video = std::make_unique<film::VideoFile>(
        *options.video, 1.0 / (video_every * config.control_dt_s), film::frame_size(vs));
  }
  std::vector<film::Frame> strip;
  auto frame_of = [&](long cycle_index, const SimulatedRobot& robot) {
    film::Frame f;
    f.cycle = cycle_index;
    const Observation o = robot.observe();
    f.time_s = o.time_s;
    f.torso_m = o.torso_position_m;
    f.distance_cm = 100.0 * (o.torso_position_m.x() - start.x());
    f.fallen = o.fallen;
    std::vector<std::pair<std::string, Eigen::Isometry3d>> poses;
    for (const auto& b : robot.body_poses()) poses.emplace_back(b.link, b.pose);
    f.shapes = robot_shapes(model, poses);
    return f;
  };
  long last_strip = -1, last_video = -1, cycles = 0;
  FilmedRobot filmed(sim, [&](long c, const SimulatedRobot& robot) {
    cycles = c + 1;
    const bool want_strip = options.png && c % options.every_cycles == 0;
    const bool want_video = video && c % video_every == 0;
    if (!want_strip && !want_video) return;
    film::Frame f = frame_of(c, robot);
    if (want_video) {
      video->add(film::frame_image(f, vs));
      last_video = c;
    }
    if (want_strip) {
      strip.push_back(std::move(f));
      last_strip = c;
    }
  });

  EvaluationSpec spec;
  spec.course_m = evaluation.course_cm / 100.0;
  spec.max_time_s = options.max_time_s;
  spec.record = TrialRecording::kFull;
  auto controller = policy->start(sim.cycle_s());
  EvaluatedTrial trial = run_evaluation_trial(*controller, filmed, spec, recorded.seed);

  // The last moment (the fall, or the course end) is always in the film.
  if (cycles > 0 &&
      ((options.png && last_strip != cycles - 1) || (video && last_video != cycles - 1))) {
    film::Frame f = frame_of(cycles - 1, sim);
    if (video && last_video != cycles - 1) {
      // Hold the last picture for a second, so a player shows how the trial ended.
      const cv::Mat image = film::frame_image(f, vs);
      for (int k = 0; k < std::max(1, static_cast<int>(1.0 / (video_every * config.control_dt_s)));
           ++k) {
        video->add(image);
      }
    }
    if (options.png && last_strip != cycles - 1) strip.push_back(std::move(f));
  }

  out.distance_cm = trial.result.distance_cm;
  out.fell = trial.result.fell;
  out.time_s = trial.result.time_s;
  out.cycles = cycles;
  out.record = std::move(trial.record);
  if (options.png) {
    film::FilmstripOptions fo;
    fo.title = options.title.empty() ? evaluation.policy + ", trial " + std::to_string(index) +
                                           " (seed " + std::to_string(recorded.seed) + ")"
                                     : options.title;
    char sub[256];
    std::snprintf(
        sub, sizeof sub,
        "%.1f cm in %.2f s, %s; a frame every %d cycles (%.2f s); side view left, "
        "front view right",
        out.distance_cm, out.time_s,
        out.fell ? ("fell " + to_string(trial.result.fall_direction)).c_str() : "did not fall",
        options.every_cycles, options.every_cycles * config.control_dt_s);
    fo.subtitle = sub;
    fo.columns = options.columns;
    fo.frame = options.strip_style;
    film::write_filmstrip(*options.png, strip, fo);
    out.strip_frames = static_cast<int>(strip.size());
  }
  if (video) {
    out.video_frames = video->frames();
    video->finish();
  }
  return out;
}

TrialFilmer sim_trial_filmer(const RobotModel& model, const SimConfig& config) {
  return [&model, config](const FilmRequest& request) {
    TrialFilmOptions o;
    o.every_cycles = request.every_cycles;
    o.png = request.png;
    o.title = request.title;
    // Four pairs to a row: at the page's width the frames stay readable.
    o.strip_style = film::FrameStyle{160, 190, 270.0, 0.2, 0.28, 2};
    o.columns = 4;
    TrialFilm film = film_trial(request.evaluation_dir, request.trial_index, model, config, o);
    FilmOutcome out;
    out.frames = film.strip_frames;
    out.distance_cm = film.distance_cm;
    out.fell = film.fell;
    out.time_s = film.time_s;
    out.record = std::move(film.record);
    return out;
  };
}

}  // namespace gaitcoach::cli
