#include "robot/io/staging_dir.hpp"

#include <unistd.h>

#include <atomic>
#include <string>
#include <system_error>

#include "robot/error.hpp"

namespace gaitcoach::robot {
namespace {

std::filesystem::path beside(const std::filesystem::path& dir, const std::string& what) {
  static std::atomic<unsigned long> counter{0};
  return dir.parent_path() /
         ("." + dir.filename().string() + "." + what + "-" + std::to_string(::getpid()) + "-" +
          std::to_string(counter.fetch_add(1)));
}

}  // namespace

StagingDir::StagingDir(const std::filesystem::path& final_dir) {
  final_ = final_dir.filename().empty() ? final_dir.parent_path() : final_dir;
  if (final_.empty()) throw InputError("output directory: no path given");
  final_ = std::filesystem::absolute(final_).lexically_normal();
  std::error_code ec;
  std::filesystem::create_directories(final_.parent_path(), ec);
  if (ec) {
    throw InputError("cannot create '" + final_.parent_path().string() + "': " + ec.message());
  }
  if (std::filesystem::exists(final_) && !std::filesystem::is_directory(final_)) {
    throw InputError("'" + final_.string() + "' exists and is not a directory");
  }
  tmp_ = beside(final_, "tmp");
  if (!std::filesystem::create_directory(tmp_, ec) || ec) {
    throw InputError("cannot create a temporary directory beside '" + final_.string() +
                     "': " + (ec ? ec.message() : "it exists"));
  }
}

StagingDir::~StagingDir() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::remove_all(tmp_, ec);
}

void StagingDir::commit() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::path old;
  if (std::filesystem::exists(final_)) {
    old = beside(final_, "old");
    std::filesystem::rename(final_, old, ec);
    if (ec) throw InputError("cannot replace '" + final_.string() + "': " + ec.message());
  }
  std::filesystem::rename(tmp_, final_, ec);
  if (ec) {
    if (!old.empty()) {
      std::error_code ignored;
      std::filesystem::rename(old, final_, ignored);
    }
    throw InputError("cannot move the new '" + final_.string() + "' into place: " + ec.message());
  }
  committed_ = true;
  if (!old.empty()) std::filesystem::remove_all(old, ec);
}

}  // namespace gaitcoach::robot
