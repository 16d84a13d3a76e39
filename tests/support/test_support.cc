#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>
#include <thread>

#include "robot/error.hpp"

namespace gaitcoach::testing {

std::filesystem::path source_dir() {
  return GAITCOACH_SOURCE_DIR;
}
std::filesystem::path shared_dir() {
  return GAITCOACH_SHARED_DIR;
}

namespace {

std::filesystem::path process_temp_root() {
  const char* base = std::getenv("GAITCOACH_TEST_TMP");
  return std::filesystem::path(base ? base : "/tmp/gaitcoach-test") / std::to_string(::getpid());
}

// The process's folder is removed when every test in it passed, and kept to be looked at when one
// failed.
class RemoveTempRootWhenPassed : public ::testing::Environment {
 public:
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Passed()) return;
    std::error_code ignored;
    std::filesystem::remove_all(process_temp_root(), ignored);
  }
};

[[maybe_unused]] ::testing::Environment* const remove_temp_root =
    ::testing::AddGlobalTestEnvironment(new RemoveTempRootWhenPassed);

}  // namespace

std::filesystem::path temp_dir(const std::string& name) {
  // ctest runs each test in a process of its own, two at a time, and a suite's set-up runs again
  // in each: the folder is this process's, so that one test's set-up cannot remove another's files.
  const std::filesystem::path dir = process_temp_root() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::map<std::string, std::string> output_files(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::filesystem::path rel = std::filesystem::relative(e.path(), dir);
    const std::string top = rel.begin()->string();
    if (!e.is_regular_file() || top == ".resume" || top == ".shards" || top == "slurm") continue;
    files[rel.string()] = read_file(e.path());
  }
  return files;
}

std::string shell_join(const std::vector<std::string>& args) {
  std::string line;
  for (const auto& a : args) line += (line.empty() ? "'" : " '") + a + "'";
  return line;
}

std::vector<std::string> short_sensitivity_sweep(const std::filesystem::path& cycle,
                                                 const std::filesystem::path& db,
                                                 const std::filesystem::path& out) {
  return {"sensitivity",
          "--cycle",
          cycle.string(),
          "--sources",
          "mass",
          "--scales",
          "0,2",
          "--engine",
          "zmp",
          "--engine-distance",
          "0.2",
          "--trials",
          "2",
          "--course",
          "0.5",
          "--max-seconds",
          "1",
          "--threads",
          "2",
          "--db",
          db.string(),
          "--out",
          out.string()};
}

RunResult run_gaitcoach(const std::string& args, double timeout_s) {
  // Tests run in processes of their own, two at a time: the folder is this process's, and gone
  // once the output is read.
  const auto dir = temp_dir("run-" + std::to_string(std::hash<std::string>{}(args)));
  const auto out = dir / "stdout";
  const auto err = dir / "stderr";
  const std::string limit =
      timeout_s > 0 ? "timeout -k 5 " + std::to_string(timeout_s) + " " : std::string();
  const std::string command = limit + "'" + GAITCOACH_BINARY + "' " + args + " >'" + out.string() +
                              "' 2>'" + err.string() + "'";
  const int raw = std::system(command.c_str());
  RunResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = read_file(out);
  r.err = read_file(err);
  // Under `make sanitize` the binary is instrumented too and aborts on a report; a test that
  // expects a failing exit status would still pass, so a report on stderr fails it here.
  for (const char* report : {"ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:"}) {
    if (r.err.find(report) != std::string::npos) {
      ADD_FAILURE() << "gaitcoach " << args << ": sanitizer report\n" << r.err;
      break;
    }
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  return r;
}

void expect_one_line_error(const RunResult& r, const std::vector<std::string>& words) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error:", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const auto& w : words) {
    EXPECT_NE(r.err.find(w), std::string::npos) << "'" << w << "' not in: " << r.err;
  }
  EXPECT_TRUE(r.out.empty()) << "a failed run printed: " << r.out;
}

bool wait_for_path(const std::filesystem::path& path) {
  for (int i = 0; i < 3000; ++i) {
    if (std::filesystem::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace gaitcoach::testing
