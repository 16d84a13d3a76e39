#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/uses.hpp"
#include "reports/results.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

// `gaitcoach tune`: a policy's free parameters chosen on tuning seeds, never on the seeds an
// evaluation reports (docs/deviations.md, "Seeds"). Every candidate is evaluated on the same
// trials (seed, seed + 1, ...), so candidates differ by their values alone; the choice is the
// row that finished most trials, then the one with the highest median distance, then the one
// evaluated first.

struct TuneParameter {
  std::string name;            // a name of tunable_parameters(policy)
  std::vector<double> values;  // in the order given
};

// Grid: every combination, the first parameter varying slowest. Coordinate: from the first
// value of every parameter, one parameter at a time over its values with the others held at the
// best so far, in the order given, for up to `passes` passes or until a pass changes nothing;
// a combination already evaluated is not evaluated again.
enum class TuneSearch { kGrid, kCoordinate };
std::string to_string(TuneSearch search);                // "grid", "coordinate"
TuneSearch tune_search_from_string(const std::string&);  // throws InputError

struct TuneSpec {
  std::string policy;
  std::optional<std::filesystem::path> policy_dir;
  PolicyOptions base;  // the options every candidate shares (the flags besides --param)
  std::vector<TuneParameter> parameters;
  TuneSearch search = TuneSearch::kGrid;
  int passes = 2;             // coordinate search only
  EvaluationSpec evaluation;  // trials, seed, threads, course; record is ignored (none)
  // Seeds tune must never evaluate (the evaluation's range, [first, last]); refused up front
  // when they overlap [seed, seed + trials - 1].
  std::optional<std::pair<std::uint64_t, std::uint64_t>> evaluation_seeds;
  // Where the trials of the candidate evaluated `row`-th (0, 1, ...) are kept as they end and
  // found again when a killed tune is resumed (`tune --resume`); none: not kept.
  std::function<TrialStore*(std::size_t row)> row_store;
};

struct TuneRow {
  std::vector<std::pair<std::string, double>> values;  // in the parameters' order
  Evaluation evaluation;
  DistanceSummary summary;
};

struct TuneResult {
  std::vector<TuneRow> rows;  // in evaluation order
  std::size_t chosen = 0;
  std::pair<std::uint64_t, std::uint64_t> tuning_seeds;  // [first, last]
};

// The parameters `tune --param` takes for a policy, and what each sets (PolicyOptions).
const std::vector<std::string>& tunable_parameters(const std::string& policy);
// Sets parameter `name` to `value`; throws InputError (one sentence naming --param, the
// parameter and what is expected) for a name the policy does not take or a value out of range.
void set_parameter(PolicyOptions& options, const std::string& policy, const std::string& name,
                   double value);
// `--param NAME=V1,V2,...`: throws InputError naming the text for a missing '=', an empty or
// non-numeric value, a value given twice, or any error of set_parameter.
TuneParameter parse_tune_parameter(const std::string& policy, const std::string& text);

// True when row a is better than row b by the objective (finished, then median); equal rows are
// not better, so the earlier evaluated stays chosen.
bool tune_better(const DistanceSummary& a, const DistanceSummary& b);
inline constexpr const char* kTuneObjective =
    "most trials finished, then the highest median distance; a tie goes to the row evaluated "
    "first";

// Runs the search. Throws InputError for no parameters, a parameter given twice, any error of
// set_parameter or make_policy (checked for every candidate before any trial runs), and tuning
// seeds that overlap spec.evaluation_seeds. Identical at any thread count.
TuneResult run_tune(const CycleDirectory& cycle, const RobotFactory& factory, const TuneSpec& spec,
                    const std::function<void(const std::string&)>& log = {});

// tune.json: the spec (policy, search, objective, seeds, parameters), every row (values,
// distances, median, quartiles, finished) and the choice. `extra` is merged in (cycle, commit).
nlohmann::ordered_json to_json(
    const TuneResult& result, const TuneSpec& spec,
    const nlohmann::ordered_json& extra = nlohmann::ordered_json::object());

// What `evaluate --tuned DIR` takes from DIR/tune.json.
struct TunedChoice {
  std::string policy;
  std::vector<std::pair<std::string, double>> values;
  std::pair<std::uint64_t, std::uint64_t> tuning_seeds;
  std::filesystem::path file;
};
// Throws InputError naming the file for a missing file or a field that is not as tune writes it.
TunedChoice read_tuned_choice(const std::filesystem::path& dir);

// Whether [a.first, a.second] and [b.first, b.second] share a seed.
bool seed_ranges_overlap(std::pair<std::uint64_t, std::uint64_t> a,
                         std::pair<std::uint64_t, std::uint64_t> b);
// "FIRST-LAST" (or one seed); throws InputError naming `flag`.
std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text,
                                                         const std::string& flag);

}  // namespace gaitcoach::controller
