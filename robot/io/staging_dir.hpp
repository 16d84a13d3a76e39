#pragma once

#include <filesystem>

namespace gaitcoach::robot {

// A directory written in full before anyone sees it: files go into a temporary directory beside
// `final_dir`; commit() moves it into place (replacing an older `final_dir` only once the new
// one is complete). Destroyed without commit(), the temporary directory is removed, so a failed
// report leaves nothing half-written behind. Throws InputError when the parent directory cannot
// be created or written.
class StagingDir {
 public:
  explicit StagingDir(const std::filesystem::path& final_dir);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const std::filesystem::path& path() const { return tmp_; }
  const std::filesystem::path& final_path() const { return final_; }
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path tmp_;
  bool committed_ = false;
};

}  // namespace gaitcoach::robot
