#include "controller/cli/sim_factory.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>

#include "controller/cli/uses.hpp"
#include "robot/io/fnv1a.hpp"
#include "sim/sim_robot.hpp"
#include "sim/simulated_robot.hpp"

namespace gaitcoach::cli {

RobotFactory sim_factory(const RobotModel& model, const SimConfig& config) {
  return [&model, config](std::uint64_t seed) -> std::unique_ptr<ObservedRobot> {
    SimConfig c = config;
    c.seed = seed;
    return make_sim_robot(model, c);
  };
}

std::string iso_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

std::string config_hash(const std::string& text) {
  const std::uint64_t h = fnv1a(text);
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

}  // namespace gaitcoach::cli
