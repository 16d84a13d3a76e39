#include "controller/cli/shards.hpp"

#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "controller/cli/resume_flags.hpp"
#include "controller/cli/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"

extern char** environ;

namespace gaitcoach::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kShardsFolder = ".shards";
constexpr const char* kDoneEntry = "shard";
constexpr const char* kAttemptEntry = "attempt";

// What a Slurm job asks for, from measurements on a 2-core machine (docs/scale-out.md): an
// evaluation of open-loop trials on the pads soles ran at 5.6 simulated seconds per CPU second
// (bench_walk: 7.5), so a trial at its time limit costs at most max_trial_s / 5 CPU seconds; an
// evaluate process on 2 threads peaked at 94 MiB, a regress run at 104 MiB.
constexpr double kSimulatedSecondsPerCpuSecond = 5.0;
int memory_mib(int threads) {
  return 160 + 48 * threads;  // 256 MiB at 2 threads: the peak and a margin of 2.5
}

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

fs::path shard_dir(const fs::path& out, int index) {
  return out / kShardsFolder / std::to_string(index);
}

// A word for bash, in single quotes.
std::string shell_word(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::optional<fs::path> find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

struct ProgramRun {
  int status = -1;  // the exit status; 128 + N for a signal N
  std::string out;
  std::string err;
};

int exit_status(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return -1;
}

// Runs `argv` (argv[0] looked up on PATH) and waits; `capture`: its stdout and stderr are read
// into the result, else they are this process's own.
ProgramRun run_program(const std::vector<std::string>& argv, bool capture) {
  std::vector<char*> cargv;
  std::vector<std::string> copy = argv;
  for (auto& a : copy) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  std::array<int, 2> out_pipe{-1, -1}, err_pipe{-1, -1};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (capture) {
    if (::pipe(out_pipe.data()) != 0 || ::pipe(err_pipe.data()) != 0) {
      throw std::runtime_error(std::string("cannot make a pipe: ") + std::strerror(errno));
    }
    posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
    for (int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) {
      posix_spawn_file_actions_addclose(&actions, fd);
    }
  }
  pid_t pid = -1;
  const int spawned = ::posix_spawnp(&pid, cargv[0], &actions, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ProgramRun run;
  if (capture) {
    ::close(out_pipe[1]);
    ::close(err_pipe[1]);
    std::array<pollfd, 2> fds{{{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}}};
    std::array<std::string*, 2> into{&run.out, &run.err};
    int open_fds = 2;
    while (spawned == 0 && open_fds > 0) {
      if (::poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) continue;
        break;
      }
      for (std::size_t k = 0; k < fds.size(); ++k) {
        if (fds[k].fd < 0 || fds[k].revents == 0) continue;
        char buffer[4096];
        const ssize_t n = ::read(fds[k].fd, buffer, sizeof buffer);
        if (n > 0) {
          into[k]->append(buffer, static_cast<std::size_t>(n));
        } else if (n == 0 || errno != EINTR) {
          ::close(fds[k].fd);
          fds[k].fd = -1;
          --open_fds;
        }
      }
    }
    for (const auto& f : fds) {
      if (f.fd >= 0) ::close(f.fd);
    }
  }
  if (spawned != 0) {
    throw std::runtime_error("cannot run " + argv.front() + ": " + std::strerror(spawned));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("cannot wait for " + argv.front());
  }
  run.status = exit_status(status);
  return run;
}

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  return line.empty() ? "(no message)" : line;
}

// The command line of one shard: this binary, the command, every flag as given but the
// executor's, the threads a shard runs with and the shard.
std::vector<std::string> shard_argv(const Args& args, int threads, const std::string& shard) {
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program's path: " + ec.message());
  std::vector<std::string> argv{self.string(), args.command()};
  for (auto& a :
       args.given({"shards", "shard", "executor", "retries", "slurm-arg", "resume", "threads"})) {
    argv.push_back(a);
  }
  argv.push_back("--threads=" + std::to_string(threads));
  argv.push_back("--shard=" + shard);
  return argv;
}

bool shard_done_on_disk(const fs::path& out, int index) {
  std::error_code ec;
  return fs::exists(
      shard_dir(out, index) / RunJournal::kFolder / (std::string(kDoneEntry) + ".json"), ec);
}

std::string shard_list(const std::vector<int>& shards) {
  std::string s;
  for (int k : shards) s += (s.empty() ? "" : ",") + std::to_string(k);
  return s;
}

// --- local: each shard in turn, as a child process -------------------------------------------

std::vector<std::string> run_local(const Args& args, const ShardOptions& o, const fs::path& out,
                                   const ShardCost& cost, const std::vector<int>& todo) {
  std::vector<std::string> failed;
  for (int k : todo) {
    const auto argv =
        shard_argv(args, cost.threads, std::to_string(k) + "/" + std::to_string(o.shards));
    int attempts = 0;
    while (!shard_done_on_disk(out, k) && attempts <= o.retries) {
      ++attempts;
      const ProgramRun r = run_program(argv, false);
      if (r.status != 0 && !shard_done_on_disk(out, k)) {
        std::cerr << "shard " << k << "/" << o.shards << " ended with status " << r.status
                  << (attempts <= o.retries ? ", running it again\n" : "\n");
      }
    }
    if (!shard_done_on_disk(out, k)) {
      failed.push_back("shard " + std::to_string(k) + " (" + std::to_string(attempts) +
                       " attempts; its output above)");
    }
  }
  return failed;
}

// --- slurm: one sbatch --array job, followed until every shard is done ------------------------

std::string slurm_time(double seconds) {
  const long s = static_cast<long>(std::ceil(seconds));
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return text;
}

struct SlurmTask {
  std::string job;  // the job id of its current attempt
  int attempts = 0;
  enum State { kQueued, kDone, kFailed } state = kQueued;
  std::string slurm_state;          // as squeue last said it
  int missing_done_mark_polls = 0;  // polls since it ended without the shard's done mark
};

// Slurm's job states of a task that has ended.
bool ended_state(const std::string& state) {
  static const std::set<std::string> ended = {"CD", "F",  "CA", "TO", "NF", "OOM",
                                              "PR", "BF", "DL", "RV", "SE"};
  return ended.count(state) > 0;
}

// Expands squeue's "JOB_[0-3,5%2]" (an array's pending tasks) or "JOB_4" into task ids.
std::vector<int> task_ids(const std::string& tasks) {
  std::vector<int> ids;
  std::string list = tasks;
  if (!list.empty() && list.front() == '[') list = list.substr(1, list.find(']') - 1);
  list = list.substr(0, list.find('%'));
  std::stringstream parts(list);
  std::string part;
  while (std::getline(parts, part, ',')) {
    const auto dash = part.find('-');
    try {
      const int first = std::stoi(part.substr(0, dash));
      const int last = dash == std::string::npos ? first : std::stoi(part.substr(dash + 1));
      for (int i = first; i <= last; ++i) ids.push_back(i);
    } catch (const std::exception&) {
    }
  }
  return ids;
}

// Ctrl-C (SIGINT), SIGTERM or SIGHUP while a Slurm job is followed: the handler only notes the
// signal; the follower's loop cancels the jobs (scancel) and then dies of the signal, so that an
// interrupted run leaves no array tasks running on the cluster.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void note_stop_signal(int sig) {
  g_stop_signal = sig;
}

// The handler above for SIGINT, SIGTERM and SIGHUP, as long as it lives; the earlier ones after.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = note_stop_signal;
    sigemptyset(&sa.sa_mask);
    for (std::size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], &sa, &old_[i]);
  }
  ~StopSignals() { restore(); }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  void restore() {
    for (std::size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], &old_[i], nullptr);
  }

 private:
  static constexpr std::array<int, 3> kSignals{SIGINT, SIGTERM, SIGHUP};
  std::array<struct sigaction, 3> old_{};
};

class SlurmFollower {
 public:
  SlurmFollower(const ShardOptions& o, const fs::path& out, const fs::path& script)
      : o_(o), out_(out), script_(script) {}

  std::string submit(const std::vector<int>& shards) {
    std::vector<std::string> argv{"sbatch", "--parsable", "--array=" + shard_list(shards)};
    argv.insert(argv.end(), o_.slurm_args.begin(), o_.slurm_args.end());
    argv.push_back(script_.string());
    const ProgramRun r = run_program(argv, true);
    const std::string id = r.out.substr(0, r.out.find_first_of(";\n"));
    if (r.status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
      throw InputError("--executor slurm: sbatch refused the job of " + script_.string() + ": " +
                       first_line(r.err.empty() ? r.out : r.err));
    }
    for (int k : shards) {
      tasks_[k].job = id;
      ++tasks_[k].attempts;
      tasks_[k].missing_done_mark_polls = 0;
    }
    std::cerr << "slurm: submitted job " << id << " (shards " << shard_list(shards) << " of "
              << o_.shards << ")\n";
    return id;
  }

  void follow(const std::vector<int>& todo) {
    for (int k : todo) tasks_[k];
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    std::string last_line;
    int squeue_failures = 0;
    StopSignals signals;
    while (true) {
      if (g_stop_signal != 0) cancel_and_stop(signals, tty);
      std::map<std::string, std::string> states;  // "JOB_TASK" -> state
      if (!poll_squeue(states)) {
        if (++squeue_failures > 30) {
          throw std::runtime_error("--executor slurm: squeue failed 30 times in a row");
        }
      } else {
        squeue_failures = 0;
      }
      std::vector<int> resubmit;
      int done = 0, running = 0, pending = 0, failed = 0;
      for (auto& [k, t] : tasks_) {
        if (t.state == SlurmTask::kQueued) {
          const auto it = states.find(t.job + "_" + std::to_string(k));
          const bool listed = it != states.end() && !ended_state(it->second);
          if (listed) {
            t.slurm_state = it->second;
          } else if (shard_done_on_disk(out_, k)) {
            t.state = SlurmTask::kDone;
          } else if (++t.missing_done_mark_polls >= 3) {
            // Ended without its done mark, three polls in a row (shared storage may show a
            // file a moment late): failed.
            const std::string log = log_path(k, t.job).string();
            if (t.attempts <= o_.retries) {
              std::cerr << "slurm: shard " << k << " (job " << t.job << ") failed, see " << log
                        << "; submitting it again (attempt " << t.attempts + 1 << " of "
                        << o_.retries + 1 << ")\n";
              resubmit.push_back(k);
            } else {
              t.state = SlurmTask::kFailed;
            }
          }
        }
        done += t.state == SlurmTask::kDone;
        failed += t.state == SlurmTask::kFailed;
        running += t.state == SlurmTask::kQueued && t.slurm_state == "R";
        pending += t.state == SlurmTask::kQueued && t.slurm_state != "R";
      }
      if (!resubmit.empty()) submit(resubmit);
      const std::string line = "slurm: " + std::to_string(done) + "/" +
                               std::to_string(tasks_.size()) + " shards done, " +
                               std::to_string(running) + " running, " + std::to_string(pending) +
                               " pending, " + std::to_string(failed) + " failed";
      if (line != last_line) {
        if (tty) {
          std::cerr << "\r" << line << std::flush;
        } else {
          std::cerr << line << "\n";
        }
        last_line = line;
      }
      if (done + failed == static_cast<int>(tasks_.size())) break;
      for (int i = 0; i < 10 && g_stop_signal == 0; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    if (tty) std::cerr << "\n";
  }

  // The run was interrupted: cancels every job with a task still queued or running, says so,
  // then dies of the signal it was sent. The shards done stay in OUT/.shards/ for --resume.
  [[noreturn]] void cancel_and_stop(StopSignals& signals, bool tty) {
    const int sig = g_stop_signal;
    std::set<std::string> jobs;
    for (const auto& [k, t] : tasks_) {
      if (t.state == SlurmTask::kQueued) jobs.insert(t.job);
    }
    std::string list;
    for (const auto& j : jobs) list += (list.empty() ? "" : ",") + j;
    if (tty) std::cerr << "\n";
    if (!jobs.empty()) {
      std::vector<std::string> argv{"scancel"};
      argv.insert(argv.end(), jobs.begin(), jobs.end());
      const ProgramRun r = run_program(argv, true);
      if (r.status == 0) {
        std::cerr << "slurm: " << ::strsignal(sig) << ": cancelled job " << list;
      } else {
        std::cerr << "slurm: " << ::strsignal(sig) << ": scancel " << list
                  << " failed: " << first_line(r.err.empty() ? r.out : r.err)
                  << "; cancel them by hand";
      }
    } else {
      std::cerr << "slurm: " << ::strsignal(sig) << ": no job left to cancel";
    }
    std::cerr << "; the shards done are kept in " << quoted(out_ / kShardsFolder)
              << " (run the command again with --resume to go on)" << std::endl;
    signals.restore();
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    std::_Exit(128 + sig);  // a signal the process ignored, or one that did not end it
  }

  std::vector<std::string> failures() const {
    std::vector<std::string> failed;
    for (const auto& [k, t] : tasks_) {
      if (t.state != SlurmTask::kFailed) continue;
      failed.push_back("shard " + std::to_string(k) + " (" + std::to_string(t.attempts) +
                       " attempts; log " + log_path(k, t.job).string() + ")");
    }
    return failed;
  }

 private:
  fs::path log_path(int k, const std::string& job) const {
    return out_ / "slurm" / ("shard-" + std::to_string(k) + "-job-" + job + ".log");
  }

  // squeue's states of the jobs followed; false when squeue failed otherwise than for jobs it
  // no longer knows (those ended long ago).
  bool poll_squeue(std::map<std::string, std::string>& states) const {
    std::set<std::string> jobs;
    for (const auto& [k, t] : tasks_) {
      if (t.state == SlurmTask::kQueued) jobs.insert(t.job);
    }
    if (jobs.empty()) return true;
    std::string list;
    for (const auto& j : jobs) list += (list.empty() ? "" : ",") + j;
    const ProgramRun r = run_program(
        {"squeue", "--noheader", "--array", "--states=all", "--jobs=" + list, "--format=%i %t"},
        true);
    if (r.status != 0) return r.err.find("Invalid job id") != std::string::npos;
    std::stringstream lines(r.out);
    std::string id, state;
    while (lines >> id >> state) {
      const auto underscore = id.find('_');
      if (underscore == std::string::npos) continue;
      const std::string job = id.substr(0, underscore);
      for (int task : task_ids(id.substr(underscore + 1))) {
        states[job + "_" + std::to_string(task)] = state;
      }
    }
    return true;
  }

  const ShardOptions& o_;
  fs::path out_;
  fs::path script_;
  std::map<int, SlurmTask> tasks_;
};

std::vector<std::string> run_slurm(const Args& args, const ShardOptions& o, const fs::path& out,
                                   const ShardCost& cost, const std::vector<int>& todo) {
  for (const char* program : {"sbatch", "squeue"}) {
    if (!find_on_path(program)) {
      throw InputError(std::string("--executor slurm: ") + program +
                       " is not on PATH (install slurm-client, or use --executor local)");
    }
  }
  // What one shard costs at most: its share of every trial set's trials, each at its time limit,
  // --threads at a time.
  const int per_shard = (cost.trials_per_set + o.shards - 1) / o.shards * cost.trial_sets;
  const int waves = (per_shard + cost.threads - 1) / cost.threads;
  const double seconds = 2.0 * waves * cost.max_trial_s / kSimulatedSecondsPerCpuSecond + 120.0;
  std::error_code cwd_ec;
  const fs::path cwd = fs::current_path(cwd_ec);
  const fs::path slurm_dir = out / "slurm";
  const fs::path script = slurm_dir / (args.command() + ".sbatch");
  std::vector<std::string> argv = shard_argv(args, cost.threads, "SHARD");
  argv.pop_back();
  std::string command;
  for (const auto& a : argv) command += shell_word(a) + " ";
  command += "--shard=\"${SLURM_ARRAY_TASK_ID}/" + std::to_string(o.shards) + "\"";
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# gaitcoach " << args.command() << " as " << o.shards
    << " shards of its trials, one Slurm array task each; written by gaitcoach --executor slurm\n"
    << "# and submitted with sbatch --array=<the shards to run>. Each task keeps its trials in\n"
    << "# " << (out / kShardsFolder).string() << "/<task>/; gaitcoach gathers them when all are "
    << "done.\n"
    << "# Asked for: CPUs " << cost.threads << " (--threads), memory " << memory_mib(cost.threads)
    << " MiB (an evaluate process on 2 threads peaks at 94 MiB), and time\n"
    << "# " << slurm_time(seconds) << ": " << per_shard << " trials of at most " << cost.max_trial_s
    << " simulated s, " << cost.threads << " at a time, at " << kSimulatedSecondsPerCpuSecond
    << " simulated s per CPU s, doubled, plus 2 min.\n"
    << "#SBATCH --job-name=gaitcoach-" << args.command() << "\n"
    << "#SBATCH --cpus-per-task=" << cost.threads << "\n"
    << "#SBATCH --mem=" << memory_mib(cost.threads) << "M\n"
    << "#SBATCH --time=" << slurm_time(seconds) << "\n"
    << "#SBATCH --output=" << (slurm_dir / "shard-%a-job-%A.log").string() << "\n"
    << "#SBATCH --chdir=" << cwd.string() << "\n"
    << "exec " << command << "\n";
  std::error_code ec;
  const bool made_slurm_dir = !fs::exists(slurm_dir, ec);
  fs::create_directories(slurm_dir, ec);
  if (ec) throw InputError("cannot create " + quoted(slurm_dir) + ": " + ec.message());
  write_file_atomic(script, s.str());
  SlurmFollower follower(o, out, script);
  try {
    follower.submit(todo);
  } catch (...) {
    // A job the cluster refused leaves nothing behind in the output folder.
    if (made_slurm_dir) fs::remove_all(slurm_dir, ec);
    throw;
  }
  follower.follow(todo);
  return follower.failures();
}

}  // namespace

std::vector<FlagSpec> shard_flags() {
  return {
      {"shards", "N",
       "cut the trials into N contiguous ranges (shards), run each through --executor, then "
       "gather them into the output a run without shards writes, byte for byte",
       "1"},
      {"executor", "NAME",
       "local (each shard in turn on this machine) or slurm (one sbatch --array job; its script "
       "and the shards' logs in OUT/slurm/)",
       "local"},
      {"retries", "N", "run a failed shard again up to N times", "1"},
      {"slurm-arg", "ARG", "passed to sbatch as it is (e.g. --partition=P, --account=A, --qos=Q)",
       "", true},
      {"shard", "K/N",
       "run only shard K of N (0 <= K < N), kept in OUT/.shards/K/; a later --shards N --resume "
       "gathers the shards (what --executor runs on each node)",
       ""}};
}

std::vector<std::string> output_neutral_flags() {
  return {"threads", "out", "shards", "executor", "retries", "slurm-arg", "shard"};
}

ShardOptions read_shard_options(const Args& args, int trials) {
  ShardOptions o;
  o.executor = args.choice("executor", {"local", "slurm"});
  o.shards = static_cast<int>(args.integer("shards", 1, 100000));
  o.retries = static_cast<int>(args.integer("retries", 0, 100));
  o.slurm_args = args.all("slurm-arg");
  if (o.shards > trials) {
    throw InputError("--shards " + std::to_string(o.shards) + ": more shards than the " +
                     std::to_string(trials) + " trials");
  }
  // The pipeline takes no --shard: it runs its evaluations' shards itself.
  if (const auto text = args.declared("shard") ? args.maybe("shard") : std::nullopt) {
    if (args.has("shards") || args.has("executor") || args.has("retries") ||
        args.has("slurm-arg")) {
      throw InputError(
          "--shard K/N runs one shard: give it without --shards, --executor, "
          "--retries and --slurm-arg");
    }
    const auto slash = text->find('/');
    ShardIndex s;
    std::size_t used_k = 0, used_n = 0;
    try {
      s.index = std::stoi(text->substr(0, slash), &used_k);
      s.count = std::stoi(text->substr(slash + 1), &used_n);
    } catch (const std::exception&) {
      used_k = 0;
    }
    if (slash == std::string::npos || used_k != slash || used_k == 0 ||
        used_n != text->size() - slash - 1 || s.count < 1 || s.index < 0 || s.index >= s.count) {
      throw InputError("--shard expects K/N with 0 <= K < N, got '" + *text + "'");
    }
    if (s.count > trials) {
      throw InputError("--shard " + *text + ": more shards than the " + std::to_string(trials) +
                       " trials");
    }
    o.shard = s;
  }
  if (args.has("slurm-arg") && o.executor != "slurm") {
    throw InputError("--slurm-arg is for --executor slurm");
  }
  return o;
}

std::pair<std::size_t, std::size_t> shard_range(const ShardIndex& shard, int trials) {
  const auto t = static_cast<std::size_t>(trials);
  const auto k = static_cast<std::size_t>(shard.index), n = static_cast<std::size_t>(shard.count);
  return {k * t / n, (k + 1) * t / n};
}

std::unique_ptr<RunJournal> open_shard_journal(const Args& args, const fs::path& out,
                                               const ShardIndex& shard,
                                               const std::string& run_time) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    throw InputError("--out " + quoted(out) + " exists and is not a directory");
  }
  return std::make_unique<RunJournal>(shard_dir(out, shard.index), args.command(),
                                      journal_config(args, output_neutral_flags()), run_time, true);
}

bool shard_done(const RunJournal& journal) {
  return journal.entry(kDoneEntry).has_value();
}

int next_shard_attempt(RunJournal& journal) {
  int attempt = 1;
  if (const auto j = journal.entry(kAttemptEntry)) {
    if (j->is_object() && (*j)["attempt"].is_number_integer()) {
      attempt = (*j)["attempt"].get<int>() + 1;
    }
  }
  journal.keep(kAttemptEntry, {{"attempt", attempt}});
  return attempt;
}

void mark_shard_done(RunJournal& journal, const ShardIndex& shard) {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  const auto attempt = journal.entry(kAttemptEntry);
  journal.keep(kDoneEntry, {{"shard", shard.index},
                            {"shards", shard.count},
                            {"attempt", attempt ? (*attempt)["attempt"] : nlohmann::json(1)},
                            {"peak_rss_mib", static_cast<double>(usage.ru_maxrss) / 1024.0},
                            {"cpu_s", static_cast<double>(usage.ru_utime.tv_sec) +
                                          1e-6 * static_cast<double>(usage.ru_utime.tv_usec)}});
}

TrialStore* ShardTrialStores::add(const std::string& prefix, int trials) {
  auto kept = std::make_unique<JournalTrialStore>(journal_, prefix);
  auto window = std::make_unique<ShardTrialStore>(*kept, shard_, trials, attempt_);
  stores_.push_back(std::move(kept));
  stores_.push_back(std::move(window));
  return stores_.back().get();
}

void say_shard_done(const ShardIndex& shard, const fs::path& out) {
  std::cout << "shard " << shard.index << "/" << shard.count << " of " << out.string() << " done\n";
}

ShardWindow::ShardWindow(const ShardIndex& shard, int trials, int attempt)
    : range_(shard_range(shard, trials)) {
  if (const char* hook = std::getenv("GAITCOACH_SHARD_DIES")) {
    int k = -1, attempts = 0;
    if (std::sscanf(hook, "%d:%d", &k, &attempts) == 2) {
      dies_ = k == shard.index && attempt <= attempts;
    }
  }
}

void ShardWindow::before_keep() const {
  if (dies_) ::raise(SIGKILL);  // its first trial run, not kept: the attempt leaves nothing
}

void run_shards(const Args& args, const ShardOptions& o, const fs::path& out, RunJournal& journal,
                const ShardCost& cost) {
  std::error_code ec;
  if (!args.has("resume")) fs::remove_all(out / kShardsFolder, ec);
  std::vector<int> todo;
  for (int k = 0; k < o.shards; ++k) {
    if (!shard_done_on_disk(out, k)) todo.push_back(k);
  }
  if (todo.size() < static_cast<std::size_t>(o.shards)) {
    std::cerr << "shards: " << o.shards - static_cast<int>(todo.size()) << " of " << o.shards
              << " done already, running " << todo.size() << "\n";
  }
  std::vector<std::string> failed;
  if (!todo.empty()) {
    failed = o.executor == "slurm" ? run_slurm(args, o, out, cost, todo)
                                   : run_local(args, o, out, cost, todo);
  }
  // Gather every shard that is done, also when others failed: --resume then runs only those.
  const nlohmann::json config = journal_config(args, output_neutral_flags());
  for (int k = 0; k < o.shards; ++k) {
    if (!shard_done_on_disk(out, k)) continue;
    const RunJournal shard(shard_dir(out, k), args.command(), config, journal.run_time(), true);
    journal.adopt(shard, {kDoneEntry, kAttemptEntry});
  }
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : "; ") + f;
    journal.keep("shards_failed", {{"failed", failed}});
    throw std::runtime_error(std::to_string(failed.size()) + " of " + std::to_string(o.shards) +
                             " shards failed: " + list +
                             "; no output written (--resume runs only the failed shards)");
  }
}

void remove_shard_journals(const fs::path& out) {
  std::error_code ec;
  fs::remove_all(out / kShardsFolder, ec);
}

}  // namespace gaitcoach::cli
