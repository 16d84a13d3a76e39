#include "controller/study/build_info.hpp"

#include "controller/uses.hpp"
#include "gaitcoach_git_commit.h"  // generated at build time (cmake/GitCommit.cmake)

namespace gaitcoach::controller {

std::string version() {
  return GAITCOACH_VERSION;
}
std::string git_commit() {
  return GAITCOACH_GIT_COMMIT;
}

}  // namespace gaitcoach::controller
