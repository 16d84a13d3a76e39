#include <unistd.h>
#include <algorithm>

#include <iostream>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/sim_factory.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/study/pipeline.hpp"

namespace gaitcoach::cli {
namespace {

int run_pipeline_command(const Args& args) {
  PipelineOptions o;
  if (args.has("quick")) o.apply_quick();
  o.out = args.str("out");
  o.seed = static_cast<std::uint64_t>(args.integer("seed", 0, 2147483647L));
  o.threads = static_cast<int>(args.integer("threads", 1, 256));
  o.speed_mps = args.positive("speed");
  if (args.has("trials")) o.evaluation_trials = static_cast<int>(args.integer("trials", 1, 10000));
  if (args.has("course")) o.course_m = args.positive("course");
  if (args.has("db")) o.db = args.str("db");
  if (args.has("tuning-seed")) {
    o.tuning_seed = static_cast<std::uint64_t>(args.integer("tuning-seed", 0, 2147483647L));
  }
  if (args.has("tuning-trials")) {
    o.tuning_trials = static_cast<int>(args.integer("tuning-trials", 1, 10000));
  }
  if (args.has("evaluation-seed")) {
    o.evaluation_seed = static_cast<std::uint64_t>(args.integer("evaluation-seed", 0, 2147483647L));
  }
  pipeline_seeds(o);  // overlapping ranges are refused before the model is loaded
  o.uncertainty = args.declared("uncertainty") ? args.str("uncertainty") : "default";
  o.run_time = iso_now();
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  o.physics_dt_s = config.physics_dt_s;
  o.control_dt_s = config.control_dt_s;
  const auto summary = run_pipeline(o, sim_factory(model, config), [](const std::string& line) {
    std::cerr << "pipeline: " << line << "\n";
  });
  // The policy column as wide as the longest label.
  int width = 6;
  for (const auto& p : summary["policies"]) {
    width = std::max(width, static_cast<int>(p["label"].get<std::string>().size()));
  }
  char line[512];
  std::snprintf(line, sizeof line, "%-*s engine  trials  median_cm  min_cm  max_cm  finished\n",
                width, "policy");
  std::cout << line;
  for (const auto& p : summary["policies"]) {
    std::snprintf(line, sizeof line, "%-*s %-7s %6d %10.1f %7.1f %7.1f %9d\n", width,
                  p["label"].get<std::string>().c_str(), p["engine"].get<std::string>().c_str(),
                  p["trials"].get<int>(), p["median_cm"].get<double>(), p["min_cm"].get<double>(),
                  p["max_cm"].get<double>(), p["finished"].get<int>());
    std::cout << line;
  }
  std::cout << "wrote " << (o.out / "summary.json").string() << "\n";
  return 0;
}

}  // namespace

Command pipeline_command() {
  Command c;
  c.name = "pipeline";
  c.summary =
      "run the papers' whole study unattended: record, capture, advise, demonstrate, train, "
      "evaluate";
  c.usage = "--out DIR [--quick] [--seed S] [--threads N]";
  c.description =
      "Records both walk engines, captures their walk cycles, lets the synthetic teacher advise\n"
      "and correct the ZMP cycle, learns the correction policies, and evaluates every policy\n"
      "with the same seeds on the course. Every choice (advice, the smoothing window, the\n"
      "sensor-joint interval, the hand-tuned A and B) is made on the tuning seeds, every reported\n"
      "evaluation on the evaluation seeds (docs/deviations.md). Writes every artefact under DIR\n"
      "and DIR/summary.json, with tuning_seeds and evaluation_seeds.";
  c.flags = {{"out", "DIR", "where everything goes", ""},
             {"quick", "", "a smoke run of a few minutes (fewer trials, a 2 m course)", ""},
             {"threads", "N", "trials run in parallel", std::to_string(default_threads())},
             {"speed", "V", "walking speed of the engines in m/s", "0.1"},
             {"trials", "N", "evaluation trials per policy (default 10, 3 with --quick)", ""},
             {"course", "M", "course length in metres (default 11.3, 2 with --quick)", ""},
             {"db", "PATH", "results history (default DIR/gaitcoach.db)", ""},
             {"tuning-seed", "S",
              "first tuning seed: advice and every tuned choice (window, interval, hand-tuned A "
              "and B) run on S, S+1, ... (default seed + 2000)",
              ""},
             {"tuning-trials", "N", "trials per tune candidate (default 10, 2 with --quick)", ""},
             {"evaluation-seed", "S",
              "first evaluation seed: every reported policy runs on S, S+1, ... (default seed + "
              "1000); refused when it overlaps the tuning, walk or demonstration seeds",
              ""}};
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_pipeline_command;
  return c;
}

}  // namespace gaitcoach::cli
