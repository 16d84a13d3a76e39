// libFuzzer target for the LoLA decoders and stream framing (make fuzz). Bytes off the robot's
// socket are untrusted: whatever they are, decoding must return an error or a message that
// re-encodes to itself, and the streams must never buffer more than one message.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "robot/error.hpp"
#include "robot/lola_protocol.hpp"
#include "tests/support/uses.hpp"

namespace {

using gaitcoach::robot::LolaActuatorMessage;
using gaitcoach::robot::LolaSensorMessage;

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void check_sensor(std::span<const std::uint8_t> bytes) {
  const auto d = gaitcoach::robot::decode_lola_sensor_message(bytes);
  if (!d.ok()) {
    check(!d.error.message.empty());
    return;
  }
  std::vector<std::uint8_t> again;
  try {
    again = gaitcoach::robot::encode_lola_sensor_message(*d.message);
  } catch (const gaitcoach::robot::InputError&) {
    return;  // a non-canonical encoding (wide string headers) that our encoder will not produce
  }
  check(again.size() == gaitcoach::robot::kLolaSensorMessageBytes);
  const auto back = gaitcoach::robot::decode_lola_sensor_message(again);
  check(back.ok() && *back.message == *d.message);
}

void check_actuator(std::span<const std::uint8_t> bytes) {
  const auto d = gaitcoach::robot::decode_lola_actuator_message(bytes);
  if (!d.ok()) {
    check(!d.error.message.empty());
    return;
  }
  const auto again = gaitcoach::robot::encode_lola_actuator_message(*d.message);
  check(again.size() == bytes.size());
  const auto back = gaitcoach::robot::decode_lola_actuator_message(again);
  check(back.ok() && *back.message == *d.message);
}

// A valid message with the input's bytes written over it at the places the input names: reaches
// the key, length and type checks that random bytes rarely get past.
std::vector<std::uint8_t> patched(std::vector<std::uint8_t> base,
                                  std::span<const std::uint8_t> patch) {
  for (std::size_t i = 0; i + 2 < patch.size(); i += 3) {
    const std::size_t at = ((std::size_t{patch[i]} << 8) | patch[i + 1]) % base.size();
    base[at] = patch[i + 2];
  }
  return base;
}

LolaSensorMessage sample_sensor() {
  LolaSensorMessage m;
  for (std::size_t k = 0; k < m.position_rad.size(); ++k) {
    m.position_rad[k] = 0.01f * static_cast<float>(k);
    m.stiffness[k] = 1.0f;
  }
  m.accelerometer_raw_mps2 = {0.0f, 0.0f, -9.81f};
  m.battery[0] = 0.9f;
  return m;
}

// Feeds bytes in pieces whose sizes the input chooses, draining after each.
template <typename Stream>
void feed(Stream& stream, std::span<const std::uint8_t> bytes, std::size_t bound) {
  std::size_t at = 0;
  std::size_t step_seed = bytes.empty() ? 1 : bytes[0];
  while (at < bytes.size()) {
    const std::size_t step = 1 + (step_seed * 131 + at) % 1024;
    const std::size_t n = step < bytes.size() - at ? step : bytes.size() - at;
    stream.append(bytes.subspan(at, n));
    at += n;
    while (auto d = stream.next()) check(d->ok() || !d->error.message.empty());
    check(stream.buffered_bytes() < bound);
    step_seed = step_seed * 7 + 3;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  check_sensor(input);
  check_actuator(input);

  static const std::vector<std::uint8_t> sensor =
      gaitcoach::robot::encode_lola_sensor_message(sample_sensor());
  static const std::vector<std::uint8_t> actuator = [] {
    LolaActuatorMessage m;
    m.sonar = std::array<bool, 2>{true, false};
    return gaitcoach::robot::encode_lola_actuator_message(m);
  }();
  check_sensor(patched(sensor, input));
  check_actuator(patched(actuator, input));

  // Garbage between good messages, torn at arbitrary places.
  std::vector<std::uint8_t> stream_bytes(sensor);
  stream_bytes.insert(stream_bytes.end(), input.begin(), input.end());
  stream_bytes.insert(stream_bytes.end(), sensor.begin(), sensor.end());
  gaitcoach::robot::LolaSensorStream sensors;
  feed(sensors, stream_bytes, gaitcoach::robot::kLolaSensorMessageBytes);

  std::vector<std::uint8_t> answer_bytes(actuator);
  answer_bytes.insert(answer_bytes.end(), input.begin(), input.end());
  answer_bytes.insert(answer_bytes.end(), actuator.begin(), actuator.end());
  gaitcoach::robot::LolaActuatorStream answers;
  feed(answers, answer_bytes, gaitcoach::robot::kLolaActuatorMessageBytes);
  return 0;
}
