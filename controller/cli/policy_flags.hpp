#pragma once

#include <vector>

#include "controller/cli/args.hpp"
#include "controller/cli/uses.hpp"
#include "controller/policy/policy_factory.hpp"

namespace gaitcoach::cli {

// The flags that switch on each of gaitcoach's additions to the papers' policies, one flag an
// addition, every one off unless given (docs/deviations.md): --correction-start,
// --refitted-gate, --sigma-floor, --local-model, --kernel and --bandwidth, --hand-tuned-joints,
// and --set NAME=VALUE for any parameter `gaitcoach tune` takes.
std::vector<FlagSpec> policy_addition_flags();
// Reads them into `options` for the policy named. Throws InputError for a flag the policy does
// not take (one sentence naming the flag and the policy) or a value out of range.
void read_policy_additions(const Args& args, const std::string& policy, PolicyOptions& options);

}  // namespace gaitcoach::cli
