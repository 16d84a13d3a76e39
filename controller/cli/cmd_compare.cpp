#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "controller/cli/command.hpp"
#include "controller/cli/uses.hpp"
#include "reports/evaluation_io.hpp"
#include "reports/paired.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"

namespace gaitcoach::cli {
namespace {

struct Side {
  std::vector<TrialResult> trials;
  std::vector<nlohmann::json> documents;
  std::vector<std::string> names;
  std::string description;  // "sine open-loop (2 evaluations, 40 trials)"
  double course_cm = 0.0;   // of its first evaluation
};

Side read_side(const std::vector<std::string>& dirs, const std::string& flag) {
  if (dirs.empty()) throw InputError("gaitcoach compare: give --" + flag + " EVAL_DIR");
  Side side;
  std::vector<std::string> labels;
  for (const auto& d : dirs) {
    nlohmann::json doc = read_evaluation_json(d);
    const Evaluation e = evaluation_from_json(doc, evaluation_json_path(d).string());
    if (e.trials.empty()) {
      throw InputError(evaluation_json_path(d).string() + ": the evaluation has no trials");
    }
    side.trials.insert(side.trials.end(), e.trials.begin(), e.trials.end());
    if (side.course_cm == 0.0) side.course_cm = e.course_cm;
    std::string label = (e.engine.empty() ? "" : e.engine + " ") + e.policy;
    // The physics engine, named when it is not Bullet (files written before the engines were
    // named ran on Bullet): two engines' trials pair by seed, and the lines say which is which.
    if (doc.contains("physics") && doc["physics"].is_string() && doc["physics"] != "bullet") {
      label += " on " + doc["physics"].get<std::string>();
    }
    if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
    side.documents.push_back(std::move(doc));
    side.names.push_back(d);
  }
  std::string joined;
  for (const auto& l : labels) joined += (joined.empty() ? "" : " + ") + l;
  side.description = joined + " (" + std::to_string(dirs.size()) +
                     (dirs.size() == 1 ? " evaluation, " : " evaluations, ") +
                     std::to_string(side.trials.size()) + " trials)";
  return side;
}

std::string fixed1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string ratio_text(const std::optional<double>& r) {
  if (!r) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "x%.2f", *r);
  return buf;
}

// "p = 0.021", "p < 0.001".
std::string p_is(double p) {
  const std::string text = format_p(p);
  return text.front() == '<' ? "p " + text : "p = " + text;
}

nlohmann::ordered_json sign_test_json(const SignTest& t) {
  return {{"n", t.n},
          {"candidate_side", t.higher},
          {"p_two_sided", t.p_two_sided},
          {"p_candidate_better", t.p_higher},
          {"p_candidate_worse", t.p_lower}};
}

int run_compare(const Args& args) {
  if (!args.positional().empty()) {
    throw InputError("gaitcoach compare: unexpected argument '" + args.positional().front() +
                     "' (give evaluations with --baseline and --candidate)");
  }
  const double tie_cm = args.number("tie-cm");
  if (!(tie_cm >= 0.0) || !std::isfinite(tie_cm)) {
    throw InputError("gaitcoach compare: --tie-cm must be a number >= 0, got " +
                     args.str("tie-cm"));
  }
  const Side baseline = read_side(args.all("baseline"), "baseline");
  const Side candidate = read_side(args.all("candidate"), "candidate");
  std::vector<nlohmann::json> documents = baseline.documents;
  documents.insert(documents.end(), candidate.documents.begin(), candidate.documents.end());
  std::vector<std::string> names = baseline.names;
  names.insert(names.end(), candidate.names.begin(), candidate.names.end());
  if (const auto why = pairing_mismatch(documents, names, args.has("across-steps"))) {
    throw InputError("gaitcoach compare: cannot pair trials by seed: " + *why);
  }
  // On the course both sides share (pairing_mismatch checked it).
  const PairedComparison c =
      compare_paired(baseline.trials, candidate.trials, tie_cm, baseline.course_cm);
  std::optional<BootstrapInterval> interval;
  if (args.has("bootstrap")) {
    interval =
        bootstrap_median_difference(c, static_cast<int>(args.integer("bootstrap", 100, 10000000)));
  }

  std::ostringstream out;
  out << "baseline:  " << baseline.description << "\n"
      << "candidate: " << candidate.description << "\n"
      << "paired by seed: " << c.pairs << " trials";
  if (c.unmatched_baseline || c.unmatched_candidate) {
    out << " (left out, seed on one side only: " << c.unmatched_baseline << " baseline, "
        << c.unmatched_candidate << " candidate)";
  }
  out << "\nmedian:   " << fixed1(c.median_baseline_cm) << " cm -> "
      << fixed1(c.median_candidate_cm) << " cm (" << ratio_text(c.median_ratio) << ")\n"
      << "finished: " << c.finished_baseline << " -> " << c.finished_candidate << " of " << c.pairs
      << "\n"
      << "on the same seed the candidate walked further in " << c.further << ", shorter in "
      << c.shorter << ", within " << fixed1(c.tie_cm) << " cm in " << c.tied << "\n"
      << "sign test over the " << c.distance.n << " untied pairs: " << p_is(c.distance.p_two_sided)
      << " two-sided; candidate further: " << p_is(c.distance.p_higher) << "\n"
      << "finished by one side only: candidate " << c.finished_only_candidate << ", baseline "
      << c.finished_only_baseline << "; exact McNemar " << p_is(c.finishing.p_two_sided)
      << " two-sided\n";
  if (interval) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "median difference: %+.1f cm, bootstrap 95 %% interval [%+.1f, %+.1f] (%d "
                  "resamples of the pairs)\n",
                  interval->estimate_cm, interval->low_cm, interval->high_cm, interval->resamples);
    out << buf;
  }

  if (const auto json_path = args.maybe("json")) {
    nlohmann::ordered_json j;
    j["baseline"] = baseline.names;
    j["candidate"] = candidate.names;
    j["tie_cm"] = c.tie_cm;
    j["pairs"] = c.pairs;
    j["unmatched_baseline"] = c.unmatched_baseline;
    j["unmatched_candidate"] = c.unmatched_candidate;
    j["median_baseline_cm"] = c.median_baseline_cm;
    j["median_candidate_cm"] = c.median_candidate_cm;
    j["median_ratio"] = c.median_ratio ? nlohmann::ordered_json(*c.median_ratio) : nullptr;
    j["further"] = c.further;
    j["shorter"] = c.shorter;
    j["tied"] = c.tied;
    j["distance_sign_test"] = sign_test_json(c.distance);
    j["finished_baseline"] = c.finished_baseline;
    j["finished_candidate"] = c.finished_candidate;
    j["finished_only_candidate"] = c.finished_only_candidate;
    j["finished_only_baseline"] = c.finished_only_baseline;
    j["finishing_mcnemar"] = sign_test_json(c.finishing);
    if (interval) {
      j["median_difference_bootstrap"] = {{"estimate_cm", interval->estimate_cm},
                                          {"low_cm", interval->low_cm},
                                          {"high_cm", interval->high_cm},
                                          {"level", interval->level},
                                          {"resamples", interval->resamples}};
    }
    write_file_atomic(*json_path, j.dump(2) + "\n");
  }
  std::cout << out.str();
  return 0;
}

}  // namespace

Command compare_command() {
  Command c;
  c.name = "compare";
  c.takes_positional = true;
  c.summary = "compare two policies trial by trial on the same seeds (sign and McNemar tests)";
  c.usage = "--baseline EVAL_DIR... --candidate EVAL_DIR... [--tie-cm CM] [--json FILE]";
  c.description =
      "Pairs the trials of the baseline's and the candidate's evaluations (from `gaitcoach\n"
      "evaluate` or a pipeline run's evaluations/) by seed: a seed fixes the trial's world, so\n"
      "each pair is one robot on one floor under the two policies. Prints the medians over the\n"
      "paired trials, how many pairs the candidate walked further or shorter (closer than\n"
      "--tie-cm counts as tied), the exact sign test over the untied pairs, and the exact\n"
      "McNemar test on finishing the course. Each flag may repeat to pool evaluations of other\n"
      "seeds. The evaluations must share course, uncertainty and simulation steps (with\n"
      "--across-steps, only course and uncertainty).";
  c.flags = {
      {"baseline", "EVAL_DIR", "an evaluation of the policy compared against", "", true},
      {"candidate", "EVAL_DIR", "an evaluation of the policy being judged", "", true},
      {"tie-cm", "CM", "pairs closer than this are tied (one step of the walk)",
       fixed1(kDefaultTieCm)},
      {"json", "FILE", "also write the comparison as JSON", ""},
      {"across-steps", "",
       "pair evaluations made with other physics or control steps (a seed draws the same world "
       "at any step): to compare simulator settings, e.g. --physics-dt 0.002 against 0.001",
       ""},
      {"bootstrap", "N",
       "also a 95 % bootstrap interval of the difference of the medians, the pairs resampled N "
       "times (seeded: the same interval every run)",
       ""},
  };
  c.run = run_compare;
  return c;
}

}  // namespace gaitcoach::cli
