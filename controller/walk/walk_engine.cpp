#include "controller/walk/walk_engine.hpp"

#include "controller/uses.hpp"
#include "controller/walk/sine_walk.hpp"
#include "controller/walk/zmp_walk.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

std::unique_ptr<WalkEngine> make_walk_engine(const WalkEngineOptions& o) {
  if (!o.overrides.is_object()) throw InputError("walk parameters must be a JSON object");
  if (o.engine == "zmp") {
    return std::make_unique<ZmpWalk>(ZmpWalk::params_from(o.overrides, o.speed_mps), o.speed_mps,
                                     o.cycle_s);
  }
  if (o.engine == "sine") {
    return std::make_unique<SineWalk>(SineWalk::params_from(o.overrides, o.speed_mps, o.cycle_s),
                                      o.speed_mps, o.cycle_s);
  }
  throw InputError("unknown walk engine '" + o.engine + "' (expected zmp or sine)");
}

}  // namespace gaitcoach::controller
