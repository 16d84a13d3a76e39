#include <cstdio>
#include <iostream>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/trial_film.hpp"
#include "controller/cli/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::cli {
namespace {

int run_film(const Args& args) {
  const std::filesystem::path trial_dir = args.str("trial");
  if (trial_dir.empty()) throw InputError("gaitcoach film: give --trial EVALUATION_DIR");
  const std::filesystem::path out = args.str("out");
  if (out.empty()) throw InputError("gaitcoach film: give --out FILE.png");
  if (out.extension() != ".png") {
    throw InputError("--out '" + out.string() +
                     "': the filmstrip is a PNG, its name must end in .png");
  }
  // Checked before minutes of simulation, not after.
  auto check_dir = [](const std::filesystem::path& file, const char* flag) {
    const auto dir = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
    if (!std::filesystem::is_directory(dir)) {
      throw InputError(std::string("--") + flag + " '" + file.string() + "': the directory '" +
                       dir.string() + "' does not exist");
    }
  };
  check_dir(out, "out");
  if (const auto v = args.maybe("video")) check_dir(*v, "video");
  TrialFilmOptions o;
  o.every_cycles = static_cast<int>(args.integer("every", 1, 100000));
  o.png = out;
  if (const auto v = args.maybe("video")) o.video = *v;
  if (const auto p = args.maybe("policy-dir")) o.policy_dir = *p;
  o.max_time_s = args.positive("max-seconds");
  o.columns = static_cast<int>(args.integer("columns", 1, 50));
  const int index = static_cast<int>(args.integer("index", 0, 1000000));
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  const TrialFilm film = film_trial(trial_dir, index, model, config, o);

  std::printf("%s trial %d (seed %llu): %.1f cm in %.2f s, %s (evaluation.json: %.1f cm)\n",
              film.policy.c_str(), index, static_cast<unsigned long long>(film.seed),
              film.distance_cm, film.time_s, film.fell ? "fell" : "did not fall",
              film.recorded_distance_cm);
  if (std::abs(film.distance_cm - film.recorded_distance_cm) > 0.05) {
    std::cerr << "warning: the re-simulated trial differs from the recorded one; was the "
                 "evaluation made with another binary or other --uncertainty/--no-noise flags?\n";
  }
  std::cout << out.string() << " (" << film.strip_frames << " frames)\n";
  if (o.video) std::cout << o.video->string() << " (" << film.video_frames << " frames)\n";
  return 0;
}

}  // namespace

Command film_command() {
  Command c;
  c.name = "film";
  c.summary = "film one trial of an evaluation: a filmstrip PNG and an AVI video";
  c.usage = "--trial EVAL_DIR --index I --out FILE.png [--every N] [--video FILE.avi]";
  c.description =
      "Re-simulates trial I of an evaluation from its seed (evaluation.json records the seed,\n"
      "the cycle directory, the policy and the course), and draws the robot's collision shapes\n"
      "from the side and from the front with the floor grid, the time and the distance: one\n"
      "frame every N control cycles up to the fall into the filmstrip, and with --video a\n"
      "Motion-JPEG AVI at 25 frames per simulated second. The physics engine and the time\n"
      "steps are those evaluation.json records (one that names no engine ran on Bullet); use\n"
      "the other simulation flags the evaluation was made with (--no-noise, --urdf, ...) to\n"
      "film the same trial.";
  c.flags = {{"trial", "EVAL_DIR", "an evaluation directory (evaluation.json)", ""},
             {"index", "I", "which trial, from 0", "0"},
             {"out", "FILE.png", "the filmstrip", ""},
             {"every", "N", "a filmstrip frame every N control cycles", "25"},
             {"columns", "N", "frames per row of the filmstrip", "6"},
             {"video", "FILE.avi", "also a video (Motion-JPEG in AVI)", ""},
             {"policy-dir", "DIR", "the learned policy, when evaluation.json does not name it", ""},
             {"max-seconds", "S", "simulated time limit, as the evaluation's", "600"}};
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_film;
  return c;
}

}  // namespace gaitcoach::cli
