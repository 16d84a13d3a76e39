#include "controller/build_info.hpp"

namespace gaitcoach {

std::string version() {
  return GAITCOACH_VERSION;
}
std::string git_commit() {
  return GAITCOACH_GIT_COMMIT;
}

}  // namespace gaitcoach
