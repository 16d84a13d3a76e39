#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "tests/support/uses.hpp"

namespace gaitcoach::testing {

// A fresh, empty directory for one test, under the build tree.
std::filesystem::path temp_dir(const std::string& name);

// Runs the gaitcoach binary with arguments (a shell command line after the binary); returns the
// exit status and fills stdout/stderr. With timeout_s > 0 the run is killed after that long
// (coreutils' timeout) and the status is 124.
struct RunResult {
  int status = -1;
  std::string out;
  std::string err;
};
RunResult run_gaitcoach(const std::string& args, double timeout_s = 0.0);
// Checks (with EXPECT_*) that a run failed as bad input does: exit status 2, nothing on stdout,
// one line on stderr that begins "error:" and holds each of `words`.
void expect_one_line_error(const RunResult& r, const std::vector<std::string>& words);

// The control cycle at which tests step a teacher by hand, s (the papers' 50 Hz).
inline constexpr double kCycle_s = 0.02;

// Waits up to a minute for `path` to appear (a server's socket, which it makes after building a
// simulation): a watchdog, not a timing. False when it did not.
bool wait_for_path(const std::filesystem::path& path);

// The message of the InputError f() throws; "no InputError" when it throws none.
std::string input_error_of(const std::function<void()>& f);

// `text` cut at its line ends, without them.
std::vector<std::string> lines(const std::string& text);

// Every file of an output folder but the run's bookkeeping (.resume/, .shards/, slurm/), by its
// path inside the folder, with its bytes.
std::map<std::string, std::string> output_files(const std::filesystem::path& dir);
// Each argument in single quotes, joined by spaces: a command line for run_gaitcoach.
std::string shell_join(const std::vector<std::string>& args);

// A sensitivity sweep that runs in seconds: two cells (the mass source at 0 and 2), two trials
// each of the playback of `cycle` on a 0.5 m course and of the ZMP engine over 0.2 m, into `out`.
std::vector<std::string> short_sensitivity_sweep(const std::filesystem::path& cycle,
                                                 const std::filesystem::path& db,
                                                 const std::filesystem::path& out);

std::filesystem::path source_dir();
std::filesystem::path shared_dir();
std::string read_file(const std::filesystem::path& path);

}  // namespace gaitcoach::testing
