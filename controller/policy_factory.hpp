#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controller/policy.hpp"
#include "controller/walk_cycle.hpp"

namespace gaitcoach {

// Names the evaluation accepts for --policy, in the papers' words.
const std::vector<std::string>& policy_names();

// Builds a policy by name over a cycle directory. Policies that were learned (closed-loop,
// sensor-joint) load POLICY_DIR; the others refuse one. Throws InputError for an unknown name,
// a missing or unexpected policy directory.
std::unique_ptr<WalkPolicy> make_policy(const std::string& name, const CycleDirectory& cycle,
                                        const std::optional<std::filesystem::path>& policy_dir);

}  // namespace gaitcoach
