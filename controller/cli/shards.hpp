#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "controller/capture/walk_trials.hpp"
#include "controller/cli/args.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/study/trial_set_output.hpp"
#include "robot/io/run_journal.hpp"

namespace gaitcoach::cli {

// Shards: a command that runs many seeded trials (`evaluate`, `tune`, `regress`, `walk`,
// `sensitivity`) cut into N contiguous
// ranges of its trials, run apart and gathered again.
//
//   --shard K/N    runs shard K of N: the trials [K*T/N, (K+1)*T/N) of each of the command's
//                  trial sets (T trials each), kept in OUT/.shards/K/.resume/; writes no output.
//                  A shard run again goes on where it stopped, and one already done ends at once.
//   --shards N     runs every shard not yet done through the executor, then gathers (adopts)
//                  their trials into OUT/.resume/ and writes the output exactly as a run without
//                  shards does: byte for byte, whatever N.
//   --executor     local (each shard in turn, as a child process on this machine) or slurm (one
//                  `sbatch --array` job, followed until every shard is done; a failed shard is
//                  submitted again up to --retries times). The job script and every shard's log
//                  are kept in OUT/slurm/.
//
// The shards' journals hold the command's configuration; a shard or a gathering run given other
// flags than the shards were is refused (one line naming the first that differs).

struct ShardIndex {
  int index = 0;
  int count = 1;
};

struct ShardOptions {
  std::optional<ShardIndex> shard;      // --shard K/N: this process is one shard
  int shards = 1;                       // --shards N
  std::string executor = "local";       // --executor
  int retries = 1;                      // --retries
  std::vector<std::string> slurm_args;  // --slurm-arg, passed to sbatch as given
  // Whether the command's trials go through shards (--shards N > 1 or --executor slurm).
  bool gathers() const { return !shard && (shards > 1 || executor == "slurm"); }
};

// The flags above (and the hidden test hook's documentation), for a command's flag list.
std::vector<FlagSpec> shard_flags();
// Reads and checks them; throws InputError naming the flag (an unknown executor, K not below
// N, N above the trial count, --shard with --shards or --executor).
ShardOptions read_shard_options(const Args& args, int trials);
// The flags that change nothing in a command's output: a journal leaves them out of the
// configuration it compares (--threads, --out and every shard flag).
std::vector<std::string> output_neutral_flags();

// The trial indices [first, last) of shard K of N over `trials` trials.
std::pair<std::size_t, std::size_t> shard_range(const ShardIndex& shard, int trials);

// The journal of shard K in OUT/.shards/K (reopened when it is there: a shard run again goes
// on). Its configuration is the command's, as open_journal keeps it.
std::unique_ptr<RunJournal> open_shard_journal(const Args& args, const std::filesystem::path& out,
                                               const ShardIndex& shard,
                                               const std::string& run_time);
// Whether the shard's journal says it is done, and the mark that says so (with the attempt, its
// peak memory and CPU time).
bool shard_done(const RunJournal& journal);
void mark_shard_done(RunJournal& journal, const ShardIndex& shard);
// "shard K/N of OUT done", on stdout.
void say_shard_done(const ShardIndex& shard, const std::filesystem::path& out);

// Which trials one shard runs: its own range of a trial set, the others left to the other
// shards. It also carries the test hook GAITCOACH_SHARD_DIES=K:A, which makes shard K kill
// itself (SIGKILL) as its first trial ends, before keeping it, on its first A attempts, as a node
// lost mid-run would (the re-queue and failure tests).
class ShardWindow {
 public:
  ShardWindow(const ShardIndex& shard, int trials, int attempt);
  bool wanted(std::size_t index) const { return index >= range_.first && index < range_.second; }
  // Before a trial is kept: the test hook's death, when it is set for this shard and attempt.
  void before_keep() const;

 private:
  std::pair<std::size_t, std::size_t> range_;
  bool dies_ = false;
};

// A store (TrialStore, WalkTrialStore) for one shard: `inner`, the shard's journal, for the
// trials of its window; the others are neither kept nor wanted.
template <typename Store, typename Outcome>
class ShardStore : public Store {
 public:
  ShardStore(Store& inner, const ShardIndex& shard, int trials, int attempt)
      : inner_(inner), window_(shard, trials, attempt) {}
  std::optional<Outcome> kept(std::size_t index) const override {
    return window_.wanted(index) ? inner_.kept(index) : std::nullopt;
  }
  void keep(std::size_t index, const Outcome& outcome) override {
    window_.before_keep();
    inner_.keep(index, outcome);
  }
  bool wanted(std::size_t index) const override { return window_.wanted(index); }

 private:
  Store& inner_;
  ShardWindow window_;
};
using ShardTrialStore = ShardStore<TrialStore, EvaluatedTrial>;
using ShardWalkTrialStore = ShardStore<WalkTrialStore, WalkTrialOutcome>;

// The trial stores of one shard's trial sets (tune's candidates, regress's cells, sensitivity's
// playbacks): each set's journal store, its entries named PREFIXtrial_NNN, behind the shard's
// window of that set's trials. The stores live as long as this object.
class ShardTrialStores {
 public:
  ShardTrialStores(RunJournal& journal, const ShardIndex& shard, int attempt)
      : journal_(journal), shard_(shard), attempt_(attempt) {}
  TrialStore* add(const std::string& prefix, int trials);

 private:
  RunJournal& journal_;
  ShardIndex shard_;
  int attempt_;
  std::vector<std::unique_ptr<TrialStore>> stores_;  // journal stores and their windows
};

// The attempt this run of a shard is (1 for the first), counted in the shard's journal.
int next_shard_attempt(RunJournal& journal);

// What a shard costs, for the resources a Slurm job asks for.
struct ShardCost {
  int trials_per_set = 0;      // T: trials per trial set
  int trial_sets = 1;          // candidates (tune) or 1 (evaluate)
  double max_trial_s = 600.0;  // a trial's simulated time limit
  int threads = 1;             // trials a shard runs at once (--threads)
};

// Runs every shard of the command not yet done through the executor, then adopts their trials
// into `journal` (the run's own, OUT/.resume/). Without --resume, shards of an earlier run in
// OUT/.shards/ are removed first. Throws InputError for what the user can mend (sbatch missing,
// a job the cluster refuses) and std::runtime_error naming each shard that failed for good and
// its log; the trials of the shards that were done are adopted all the same, so --resume runs
// only the others.
void run_shards(const Args& args, const ShardOptions& options, const std::filesystem::path& out,
                RunJournal& journal, const ShardCost& cost);
// Removes the shards' journals (OUT/.shards/) once their trials are in the run's output.
void remove_shard_journals(const std::filesystem::path& out);

}  // namespace gaitcoach::cli
