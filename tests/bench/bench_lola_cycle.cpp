// Our share of one LoLA cycle on the real-robot path: decode the robot's 896-byte sensor map,
// convert it, pass it through the safety layer, let the walk controller compute, clamp the
// command, and encode the 786-byte actuator map with the LEDs. The socket's own time is not in
// it (one read and one write of a Unix socket). The robot's cycle is 12 ms; the number to read
// is the median time per iteration, and real_time_factor = 12 ms / that time.
//
// Policies:
//  - open-loop playback of a 52-step cycle;
//  - the learned closed-loop policy (Algorithm 1: smoothing, anomaly gate, LwrPolicy, FK/IK),
//    its LWR fitted on 6000 seeded synthetic demonstrations (two minutes of teaching at 50 Hz,
//    about 115 per cycle position), with a sensor model so tight that the gate fires on nearly
//    every cycle: the worst case, one LWR query and one leg IK per cycle;
//  - a learned policy from disk, registered only when GAITCOACH_BENCH_POLICY_DIR is set: with
//    GAITCOACH_BENCH_CYCLE_DIR, a cycle directory and a policy directory (GAITCOACH_BENCH_POLICY,
//    default closed-loop, names it) that the policy factory can load.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "controller/playback/playback.hpp"
#include "controller/policy/closed_loop.hpp"
#include "controller/policy/lwr_policy.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/runtime/safety.hpp"
#include "controller/runtime/safety_leds.hpp"
#include "robot/lola_convert.hpp"
#include "robot/lola_leds.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// The robot end of the path, without the socket: hands out the frame just decoded and keeps
// the command the safety layer forwarded.
class DecodedFrameRobot : public RobotInterface {
 public:
  SensorFrame read() override { return frame; }
  void write(const JointCommand& command) override { forwarded = command; }
  double cycle_s() const override { return kLolaCycleS; }
  SensorFrame frame;
  JointCommand forwarded;
};

// A robot standing upright in the cycle's first posture, swaying a little from cycle to cycle so
// that a closed-loop policy sees changing readings.
std::vector<std::vector<std::uint8_t>> sensor_messages(const WalkCycle& cycle) {
  std::vector<std::vector<std::uint8_t>> out;
  for (int n = 0; n < 64; ++n) {
    SensorFrame f;
    f.joint_position_rad = cycle.at(0);
    const double sway = std::sin(2 * M_PI * n / 64.0);
    f.accelerometer_mps2 = {0.4 * sway, 0.8 * sway, 9.81};
    f.gyroscope_radps = {0.1 * sway, 0.05 * sway, 0.0};
    f.torso_angle_rad = {0.03 * sway, 0.02 * sway};
    f.fsr_kg.fill(0.3);
    f.battery_charge = 0.9;
    JointArray<double> stiffness{};
    stiffness.fill(1.0);
    out.push_back(encode_lola_sensor_message(lola_sensor_from_frame(f, stiffness, {})));
  }
  return out;
}

// One iteration = one LoLA cycle of our code. `controller` must have been started at 12 ms.
// The first 400 cycles (4.8 s) are not timed: the safety layer ramps stiffness up and the
// player blends in and reaches full swing, so that what is timed is walking.
void lola_cycle(benchmark::State& state, CycleController& controller, const WalkCycle& cycle,
                const std::function<void()>& timing_starts = {}) {
  const auto messages = sensor_messages(cycle);
  DecodedFrameRobot robot;
  SafeRobot safe(robot);
  std::size_t bytes_out = 0;
  long n = 0;
  auto one_cycle = [&]() -> bool {
    const auto decoded = decode_lola_sensor_message(messages[static_cast<std::size_t>(n % 64)]);
    if (!decoded.ok()) {
      state.SkipWithError(decoded.error.message.c_str());
      return false;
    }
    robot.frame = sensor_frame_from_lola(*decoded.message, static_cast<double>(n) * kLolaCycleS);
    const SensorFrame frame = safe.read();
    safe.write(controller.step(frame));
    const LolaLeds leds =
        lola_leds(lola_led_state(safe.state(), safe.fault().reason), frame.battery_charge);
    const auto answer =
        encode_lola_actuator_message(lola_actuator_from_command(robot.forwarded, leds));
    bytes_out += answer.size();
    benchmark::DoNotOptimize(answer.data());
    ++n;
    return true;
  };
  for (int k = 0; k < 400; ++k) {
    if (!one_cycle()) return;
  }
  if (safe.state() != SafetyState::kActive) {
    state.SkipWithError("the safety layer is not active: this would not be the walking path");
    return;
  }
  bytes_out = 0;
  const long timed_from = n;
  if (timing_starts) timing_starts();
  for (auto _ : state) {
    if (!one_cycle()) break;
  }
  const double timed = static_cast<double>(n - timed_from);
  state.counters["real_time_factor"] =
      benchmark::Counter(timed * kLolaCycleS, benchmark::Counter::kIsRate);
  state.counters["bytes_out"] =
      benchmark::Counter(static_cast<double>(bytes_out), benchmark::Counter::kAvgIterations);
}

void BM_LolaCycleOpenLoop(benchmark::State& state) {
  const WalkCycle cycle = testing::stepping_cycle(52, 0.02);
  const OpenLoopPolicy policy(cycle);
  const auto controller = policy.start(kLolaCycleS);
  state.SetLabel("open-loop playback");
  lola_cycle(state, *controller, cycle);
}
BENCHMARK(BM_LolaCycleOpenLoop)->Unit(benchmark::kMicrosecond);

std::vector<Demonstration> synthetic_demonstrations(int T, int count) {
  std::mt19937_64 rng(20100417);
  std::uniform_int_distribution<int> t_of(0, T - 1);
  std::normal_distribution<double> acc(0.0, 0.6);
  std::normal_distribution<double> mm(0.0, 8.0);
  std::vector<Demonstration> out;
  for (int i = 0; i < count; ++i) {
    Demonstration d;
    d.t = t_of(rng);
    d.sensors = {acc(rng), acc(rng)};
    d.correction = {mm(rng), mm(rng), mm(rng), mm(rng)};
    d.time_s = 0.02 * i;
    out.push_back(d);
  }
  return out;
}

void BM_LolaCycleClosedLoopLwr(benchmark::State& state) {
  const WalkCycle cycle = testing::stepping_cycle(52, 0.02);
  SensorModel sensors;
  for (int t = 0; t < cycle.T(); ++t) {
    std::array<double, kSensorChannelCount> mu{}, sigma{};
    sigma.fill(0.01);  // the swaying frames leave mu +- K sigma: the gate fires
    mu[kAccZ] = 9.81;
    sensors.mean.push_back(mu);
    sensors.sigma.push_back(sigma);
  }
  const auto lwr =
      std::make_shared<LwrPolicy>(cycle.T(), synthetic_demonstrations(cycle.T(), 6000));
  const ClosedLoopPolicy policy(cycle, sensors, lwr);
  const auto controller = policy.start_closed_loop(kLolaCycleS);
  state.SetLabel("closed-loop, LWR on 6000 demonstrations");
  long before = 0;
  lola_cycle(state, *controller, cycle, [&] { before = controller->corrections_applied(); });
  state.counters["corrected_fraction"] =
      benchmark::Counter(static_cast<double>(controller->corrections_applied() - before),
                         benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_LolaCycleClosedLoopLwr)->Unit(benchmark::kMicrosecond);

void BM_LolaCycleLearnedPolicy(benchmark::State& state) {
  const char* cycle_dir = std::getenv("GAITCOACH_BENCH_CYCLE_DIR");
  const char* policy_dir = std::getenv("GAITCOACH_BENCH_POLICY_DIR");
  const char* name = std::getenv("GAITCOACH_BENCH_POLICY");
  std::string why;
  std::optional<CycleDirectory> cycle;
  std::unique_ptr<WalkPolicy> policy;
  if (cycle_dir == nullptr || policy_dir == nullptr) {
    why = "no learned policy: set GAITCOACH_BENCH_CYCLE_DIR and GAITCOACH_BENCH_POLICY_DIR";
  } else {
    try {
      cycle = load_cycle_directory(cycle_dir);
      policy = make_policy(name ? name : "closed-loop", *cycle, std::filesystem::path(policy_dir));
    } catch (const std::exception& e) {
      why = std::string("no learned policy: ") + e.what();
    }
  }
  if (!policy) {
    state.SkipWithError(why.c_str());
    for (auto _ : state) {
    }
    return;
  }
  const auto controller = policy->start(kLolaCycleS);
  state.SetLabel(policy->name() + " from " + policy_dir);
  lola_cycle(state, *controller, cycle->cycle);
}

}  // namespace
}  // namespace gaitcoach

int main(int argc, char** argv) {
  // Only asked for, so that `make bench` does not report a policy that is not there as an error.
  if (std::getenv("GAITCOACH_BENCH_POLICY_DIR") != nullptr) {
    benchmark::RegisterBenchmark("BM_LolaCycleLearnedPolicy", gaitcoach::BM_LolaCycleLearnedPolicy)
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
