#include <iostream>

#include "controller/capture/capture.hpp"
#include "controller/capture/walk_recording.hpp"
#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::cli {
namespace {

int run_capture(const Args& args) {
  std::vector<std::string> dirs = args.all("trials");
  for (const auto& p : args.positional()) dirs.push_back(p);
  if (dirs.empty())
    throw InputError("gaitcoach capture: give --trials DIR (a `gaitcoach walk` output)");
  CaptureOptions options;
  options.T = static_cast<int>(args.integer("T", 0, 10000));
  options.skip_cycles = static_cast<int>(args.integer("skip-cycles", 0, 100));
  options.skip_last_cycles = static_cast<int>(args.integer("skip-last-cycles", 0, 100));
  options.use_phase = args.choice("method", {"phase", "periodicity"}) == "phase";
  options.smoothing_window = static_cast<int>(args.integer("smoothing", 0, 100000));
  std::vector<RecordedTrial> trials;
  std::vector<std::string> skipped;
  nlohmann::json engine = nullptr, parameters = nullptr, simulator = nullptr;
  for (const auto& dir : dirs) {
    nlohmann::json summary;
    auto loaded = load_completed_trials(dir, summary, skipped);
    if (engine.is_null() && summary.contains("engine")) engine = summary["engine"];
    if (parameters.is_null() && summary.contains("parameters")) parameters = summary["parameters"];
    if (simulator.is_null()) simulator = recorded_simulator(summary);
    for (auto& t : loaded) trials.push_back(std::move(t));
  }
  for (const auto& s : skipped) std::cerr << "capture: left out " << s << "\n";
  CaptureResult result = capture_cycle(trials, options);
  result.cycle.info["engine"] = engine;
  result.cycle.info["parameters"] = parameters;
  if (simulator.is_object() && !simulator.empty()) result.cycle.info["recorded_with"] = simulator;
  result.cycle.info["trials_used"] = trials.size();
  result.cycle.info["trials_left_out"] = skipped.size();
  const std::string out = args.str("out");
  save_cycle_directory(out, result.cycle);
  std::cout << "captured a " << result.cycle.cycle.T() << "-timestep walk cycle ("
            << result.period_s << " s) from " << result.cycles_averaged << " cycles of "
            << trials.size() << " trial(s) by " << result.method << "; wrote " << out << "\n";
  return 0;
}

}  // namespace

Command capture_command() {
  Command c;
  c.name = "capture";
  c.takes_positional = true;
  c.summary = "average recorded walks into one walk cycle and a sensor model (phase 1)";
  c.usage = "--trials DIR... --out CYCLE_DIR";
  c.description =
      "Keeps the trials that completed their distance, cuts them into walk cycles (by the\n"
      "engine's phase, or by the periodicity of the joint commands), resamples each to T\n"
      "timesteps and averages them: wc_j(t) for the 12 Joints, the other joints at their mean,\n"
      "and mu_s(t), sigma_s(t) for every sensor. Writes walk_cycle.csv, sensor_model.csv and\n"
      "cycle.json into CYCLE_DIR.";
  c.flags = {
      {"trials", "DIR", "a recording made by `gaitcoach walk`", "", true},
      {"out", "CYCLE_DIR", "the cycle directory to write", ""},
      {"T", "N", "timesteps per cycle (0: the median cycle length)", "0"},
      {"skip-cycles", "N", "cycles left out at the start of each trial", "1"},
      {"skip-last-cycles", "N",
       "complete cycles left out at the end of each trial (the stop was asked for in it)", "1"},
      {"method", "NAME", "phase (the engine's, when recorded) or periodicity", "phase"},
      {"smoothing", "N",
       "also model the readings' running mean over N control cycles, for the gate of a "
       "policy whose demonstrations were smoothed so (0: none)",
       "0"}};
  c.run = run_capture;
  return c;
}

}  // namespace gaitcoach::cli
