#include "controller/policy_factory.hpp"

#include "controller/playback.hpp"
#include "robot/error.hpp"

namespace gaitcoach {

const std::vector<std::string>& policy_names() {
  static const std::vector<std::string> names{"open-loop", "advised"};
  return names;
}

std::unique_ptr<WalkPolicy> make_policy(const std::string& name, const CycleDirectory& cycle,
                                        const std::optional<std::filesystem::path>& policy_dir) {
  if (name == "open-loop" || name == "advised") {
    // The advised walk is open-loop playback of a cycle the advice operators have changed.
    if (policy_dir) throw InputError("--policy " + name + " takes no policy directory");
    return std::make_unique<OpenLoopPolicy>(cycle.cycle, name);
  }
  std::string list;
  for (const auto& n : policy_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown policy '" + name + "' (expected one of " + list + ")");
}

}  // namespace gaitcoach
