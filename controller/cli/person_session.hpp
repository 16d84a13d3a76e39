#pragma once

#include <memory>

#include "controller/cli/args.hpp"
#include "controller/cli/live_view.hpp"
#include "controller/cli/uses.hpp"
#include "controller/runtime/paced_robot.hpp"
#include "robot/model.hpp"
#include "robot/observation.hpp"
#include "sim/sim_config.hpp"

namespace gaitcoach::cli {

// `demonstrate` with a person at the handles (--teacher wiimote[:DEVICE] or replay:FILE), on the
// simulated robot or the real one (--robot lola[:PATH]).
int run_person_demonstrate(const Args& args);

// --pace: whether the simulation keeps to the wall clock (`otherwise` when the flag is absent).
bool pace_is_wall(const Args& args, bool otherwise);
// --view PORT: the live picture's server, its address printed on stderr; null without the flag.
std::unique_ptr<LiveView> open_live_view(const Args& args, const RobotModel& model);
// The sessions' simulated robots, shown in `view` and paced by `wall` (each when not null).
RobotFactory shown_robots(const RobotModel& model, const SimConfig& config, LiveView* view,
                          WallClock* wall);

}  // namespace gaitcoach::cli
