#include "controller/evaluation/rescue.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "controller/evaluation/parallel.hpp"
#include "controller/playback/playback.hpp"
#include "controller/uses.hpp"
#include "reports/evaluation_io.hpp"
#include "robot/error.hpp"
#include "robot/foot_correction.hpp"

namespace gaitcoach::controller {
namespace {

// The cycle played open loop with one displacement of the feet, ramped in from start_s (the
// robot's clock, the one a trial's time_s is read on), held, and ramped out. With no displacement
// it is the open-loop walk played through the same path.
class ShiftedPlayback : public CycleController {
 public:
  ShiftedPlayback(const WalkCycle& cycle, double cycle_s, const NaoKinematics& kinematics,
                  FootCorrection shift, double start_s, double ramp_s, double hold_s)
      : player_(cycle, cycle_s, {}),
        kinematics_(kinematics),
        shift_(shift),
        start_s_(start_s),
        ramp_s_(ramp_s),
        hold_s_(hold_s) {}

  JointCommand step(const SensorFrame& frame) override {
    JointArray<double> q = player_.next(frame);
    if (player_.position() >= 0) {
      const double share = amount(frame.time_s);
      const auto a = shift_.as_array();
      given_ = FootCorrection::from_array({share * a[0], share * a[1], share * a[2], share * a[3]});
      q = apply_foot_correction(kinematics_, q, given_);
      if (share > 0) ++corrected_;
    }
    return full_stiffness(q);
  }
  int cycle_position() const override { return player_.position(); }
  std::optional<long> corrected_cycles() const override { return corrected_; }
  std::optional<FootCorrection> foot_correction() const override { return given_; }

 private:
  // How much of the shift is given at time_s: 0 before start_s, up to 1 over the ramp, 1 while
  // held, back to 0 over the ramp.
  double amount(double time_s) const {
    const double t = time_s - start_s_;
    if (t < 0) return 0.0;
    if (ramp_s_ > 0 && t < ramp_s_) return t / ramp_s_;
    if (t < ramp_s_ + hold_s_) return 1.0;
    const double out = t - ramp_s_ - hold_s_;
    if (ramp_s_ > 0 && out < ramp_s_) return 1.0 - out / ramp_s_;
    return 0.0;
  }

  CyclePlayer player_;
  const NaoKinematics& kinematics_;
  FootCorrection shift_;
  FootCorrection given_;
  double start_s_, ramp_s_, hold_s_;
  long corrected_ = 0;
};

TrialResult run_shifted(const WalkCycle& cycle, const NaoKinematics& kinematics,
                        const RobotFactory& factory, EvaluationSpec spec, std::uint64_t seed,
                        const FootCorrection& shift, double start_s, double ramp_s, double hold_s) {
  spec.record = TrialRecording::kNone;
  const auto robot = factory(seed);
  ShiftedPlayback controller(cycle, robot->cycle_s(), kinematics, shift, start_s, ramp_s, hold_s);
  return run_evaluation_trial(controller, *robot, spec, seed).result;
}

}  // namespace

std::vector<RescueShift> default_rescue_shifts() {
  std::vector<RescueShift> out;
  for (double mm : {10.0, 20.0, 30.0}) {
    out.push_back({"forward " + std::to_string(static_cast<int>(mm)) + " mm", {mm, 0, mm, 0}});
  }
  for (double mm : {10.0, 20.0, 30.0}) {
    out.push_back({"back " + std::to_string(static_cast<int>(mm)) + " mm", {-mm, 0, -mm, 0}});
  }
  out.push_back({"left 10 mm", {0, 10, 0, 10}});
  out.push_back({"right 10 mm", {0, -10, 0, -10}});
  out.push_back({"wider 10 mm", {0, 5, 0, -5}});
  return out;
}

std::vector<RescueTrial> probe_rescues(const WalkCycle& cycle, const NaoKinematics& kinematics,
                                       const RobotFactory& factory, const RescueSpec& spec) {
  if (cycle.T() == 0) throw InputError("rescue: the cycle is empty");
  if (spec.leads_s.empty() || spec.shifts.empty()) {
    throw InputError("rescue: give at least one lead and one shift");
  }
  for (double lead : spec.leads_s) {
    if (!(std::isfinite(lead) && lead >= 0)) {
      throw InputError("rescue: a lead must be a non-negative number of seconds, got " +
                       std::to_string(lead));
    }
  }
  if (!(std::isfinite(spec.ramp_s) && spec.ramp_s >= 0 && std::isfinite(spec.hold_s) &&
        spec.hold_s >= 0)) {
    throw InputError("rescue: ramp and hold must be non-negative numbers of seconds");
  }
  if (!(std::isfinite(spec.saved_after_s) && spec.saved_after_s > 0)) {
    throw InputError("rescue: saved_after_s must be a positive number of seconds");
  }
  if (spec.trials.trials < 1) throw InputError("rescue: at least one trial");

  const FootCorrection none;
  const auto plain = parallel_map<TrialResult>(
      static_cast<std::size_t>(spec.trials.trials), spec.trials.threads, [&](std::size_t i) {
        return run_shifted(cycle, kinematics, factory, spec.trials, spec.trials.seed + i, none, 0.0,
                           0.0, 0.0);
      });

  struct Job {
    std::size_t trial, lead, shift;
  };
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    if (!plain[i].fell) continue;
    for (std::size_t l = 0; l < spec.leads_s.size(); ++l) {
      for (std::size_t s = 0; s < spec.shifts.size(); ++s) jobs.push_back({i, l, s});
    }
  }
  const auto replays =
      parallel_map<TrialResult>(jobs.size(), spec.trials.threads, [&](std::size_t j) {
        const Job& job = jobs[j];
        const TrialResult& fell = plain[job.trial];
        EvaluationSpec replay = spec.trials;
        replay.max_time_s = std::min(spec.trials.max_time_s, fell.time_s + spec.saved_after_s);
        return run_shifted(
            cycle, kinematics, factory, replay, fell.seed, spec.shifts[job.shift].correction,
            std::max(0.0, fell.time_s - spec.leads_s[job.lead]), spec.ramp_s, spec.hold_s);
      });

  std::vector<RescueTrial> out(plain.size());
  for (std::size_t i = 0; i < plain.size(); ++i) out[i].plain = plain[i];
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    RescueTry t;
    t.lead_s = spec.leads_s[jobs[j].lead];
    t.shift = spec.shifts[jobs[j].shift].name;
    t.result = replays[j];
    t.saved = !t.result.fell;
    out[jobs[j].trial].tries.push_back(t);
  }
  return out;
}

nlohmann::ordered_json to_json(const std::vector<RescueTrial>& trials, const RescueSpec& spec) {
  nlohmann::ordered_json j;
  nlohmann::ordered_json shifts = nlohmann::ordered_json::array();
  for (const auto& s : spec.shifts) {
    shifts.push_back({{"name", s.name},
                      {"left_x_mm", s.correction.left_x_mm},
                      {"left_y_mm", s.correction.left_y_mm},
                      {"right_x_mm", s.correction.right_x_mm},
                      {"right_y_mm", s.correction.right_y_mm}});
  }
  j["spec"] = {{"seed", spec.trials.seed},
               {"trials", spec.trials.trials},
               {"course_m", spec.trials.course_m},
               {"max_time_s", spec.trials.max_time_s},
               {"leads_s", spec.leads_s},
               {"ramp_s", spec.ramp_s},
               {"hold_s", spec.hold_s},
               {"saved_after_s", spec.saved_after_s},
               {"shifts", shifts}};
  int falls = 0;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& t : trials) {
    nlohmann::ordered_json e = trial_to_json(t.plain);
    nlohmann::ordered_json tries = nlohmann::ordered_json::array();
    for (const auto& r : t.tries) {
      nlohmann::ordered_json x = {{"lead_s", r.lead_s}, {"shift", r.shift}, {"saved", r.saved}};
      x["replay"] = trial_to_json(r.result);
      tries.push_back(x);
    }
    e["tries"] = tries;
    if (t.plain.fell) ++falls;
    list.push_back(e);
  }
  j["falls"] = falls;
  nlohmann::ordered_json saved = nlohmann::ordered_json::array();
  // Every fall's tries are lead by lead, shift by shift (probe_rescues' order).
  const std::size_t per_lead = spec.shifts.size();
  for (std::size_t l = 0; l < spec.leads_s.size(); ++l) {
    for (std::size_t s = 0; s < per_lead; ++s) {
      int n = 0;
      for (const auto& t : trials) n += !t.tries.empty() && t.tries.at(l * per_lead + s).saved;
      saved.push_back({{"lead_s", spec.leads_s[l]},
                       {"shift", spec.shifts[s].name},
                       {"saved", n},
                       {"of", falls}});
    }
  }
  j["saved"] = saved;
  j["trials"] = list;
  return j;
}

}  // namespace gaitcoach::controller
