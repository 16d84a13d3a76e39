#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <msgpack.hpp>
#include <string>
#include <utility>
#include <vector>

#include "robot/lola_protocol.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach::testing {

// A sensor message whose every value is distinct, so that a value in the wrong place shows.
inline LolaSensorMessage distinct_sensor_message() {
  LolaSensorMessage m;
  for (std::size_t k = 0; k < 25; ++k) {
    const float x = static_cast<float>(k);
    m.stiffness[k] = 0.5f + 0.01f * x;
    m.position_rad[k] = -1.0f + 0.07f * x;
    m.temperature_c[k] = 30.0f + x;
    m.current_a[k] = 0.1f * x;
    m.status[k] = static_cast<std::uint8_t>(k % 4);
  }
  m.battery = {0.8f, 2.0f, -1.25f, 36.5f};
  m.accelerometer_raw_mps2 = {0.25f, -0.5f, -9.75f};
  m.gyroscope_radps = {0.01f, -0.02f, 0.03f};
  m.angles_rad = {0.04f, -0.05f};
  m.sonar_m = {0.6f, 0.7f};
  m.fsr_kg = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.8f};
  for (std::size_t i = 0; i < m.touch.size(); ++i) m.touch[i] = (i % 2) ? 1.0f : 0.0f;
  m.robot_config = {"P0000074A05S93900016", "6.0.0", "P0000073A07S96Q00027", "6.0.0"};
  return m;
}

inline LolaActuatorMessage distinct_actuator_message() {
  LolaActuatorMessage m;
  for (std::size_t k = 0; k < 25; ++k) {
    m.position_rad[k] = 0.9f - 0.05f * static_cast<float>(k);
    m.stiffness[k] = 0.04f * static_cast<float>(k);
  }
  float v = 0.0f;
  const auto fill = [&](auto& a) {
    for (auto& x : a) x = (v += 0.003f);
  };
  fill(m.leds.chest);
  fill(m.leds.l_ear);
  fill(m.leds.r_ear);
  fill(m.leds.l_eye);
  fill(m.leds.r_eye);
  fill(m.leds.l_foot);
  fill(m.leds.r_foot);
  fill(m.leds.skull);
  m.sonar = std::array<bool, 2>{true, false};
  return m;
}

// Packs a map of hand-written entries, to build messages the encoder never would.
struct Writer {
  msgpack::sbuffer buffer;
  msgpack::packer<msgpack::sbuffer> pack{buffer};
  // msgpack-cxx's pack_float turns integral floats into integers; LoLA's are float32.
  void float32(float value) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &value, 4);
    const char bytes[5] = {static_cast<char>(0xca), static_cast<char>(bits >> 24),
                           static_cast<char>(bits >> 16), static_cast<char>(bits >> 8),
                           static_cast<char>(bits)};
    buffer.write(bytes, 5);
  }
};
struct Entry {
  std::string key;
  std::function<void(Writer&)> value;
};

inline std::function<void(Writer&)> floats(std::size_t n, float value = 0.25f) {
  return [n, value](Writer& w) {
    w.pack.pack_array(static_cast<std::uint32_t>(n));
    for (std::size_t i = 0; i < n; ++i) w.float32(value);
  };
}

inline std::function<void(Writer&)> strings(std::vector<std::string> values) {
  return [values](Writer& w) {
    w.pack.pack_array(static_cast<std::uint32_t>(values.size()));
    for (const auto& s : values) w.pack.pack(s);
  };
}

// The 13 keys as the documentation lists them, each with a well-typed value: 896 bytes, or
// `shorter_by` fewer (a shorter BodyId) to make room for a test's longer entry.
inline std::vector<Entry> sensor_entries(std::size_t shorter_by = 0) {
  const std::string body_id = std::string("P0000074A05S93900016").substr(shorter_by);
  return {{"Stiffness", floats(25)},
          {"Position", floats(25)},
          {"Temperature", floats(25)},
          {"Current", floats(25)},
          {"Battery", floats(4)},
          {"Accelerometer", floats(3)},
          {"Gyroscope", floats(3)},
          {"Angles", floats(2)},
          {"Sonar", floats(2)},
          {"FSR", floats(8)},
          {"Touch", floats(14)},
          {"Status",
           [](Writer& w) {
             w.pack.pack_array(25);
             for (int i = 0; i < 25; ++i) w.pack.pack_uint8(0);
           }},
          {"RobotConfig", strings({body_id, "6.0.0", "P0000073A07S96Q00027", "6.0.0"})}};
}

inline std::vector<Entry> actuator_entries() {
  return {{"Position", floats(25)},
          {"Stiffness", floats(25)},
          {"Chest", floats(3)},
          {"LEar", floats(10)},
          {"REar", floats(10)},
          {"LEye", floats(24)},
          {"REye", floats(24)},
          {"LFoot", floats(3)},
          {"RFoot", floats(3)},
          {"Skull", floats(12)},
          {"Sonar", [](Writer& w) {
             w.pack.pack_array(2);
             w.pack.pack_false();
             w.pack.pack_false();
           }}};
}

inline void set_entry(std::vector<Entry>& entries, const std::string& key,
                      std::function<void(Writer&)> value) {
  for (auto& e : entries) {
    if (e.key == key) e.value = std::move(value);
  }
}

inline void remove_entry(std::vector<Entry>& entries, const std::string& key) {
  std::erase_if(entries, [&](const Entry& e) { return e.key == key; });
}

// The map, padded with zero bytes to `size` when shorter.
inline std::vector<std::uint8_t> pack_map(const std::vector<Entry>& entries, std::size_t size = 0) {
  Writer w;
  w.pack.pack_map(static_cast<std::uint32_t>(entries.size()));
  for (const auto& e : entries) {
    w.pack.pack(e.key);
    e.value(w);
  }
  std::vector<std::uint8_t> bytes(w.buffer.data(), w.buffer.data() + w.buffer.size());
  if (bytes.size() < size) bytes.resize(size, 0);
  return bytes;
}

// The offset of a float32 value in encoded bytes (its 0xca marker).
inline std::size_t find_float(const std::vector<std::uint8_t>& bytes, float value) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, 4);
  const std::uint8_t pattern[5] = {
      0xca, static_cast<std::uint8_t>(bits >> 24), static_cast<std::uint8_t>(bits >> 16),
      static_cast<std::uint8_t>(bits >> 8), static_cast<std::uint8_t>(bits)};
  for (std::size_t i = 0; i + 5 <= bytes.size(); ++i) {
    if (std::memcmp(&bytes[i], pattern, 5) == 0) return i;
  }
  ADD_FAILURE() << "float " << value << " not found";
  return 0;
}

inline void put_float_bits(std::vector<std::uint8_t>& bytes, std::size_t at, std::uint32_t bits) {
  bytes[at + 1] = static_cast<std::uint8_t>(bits >> 24);
  bytes[at + 2] = static_cast<std::uint8_t>(bits >> 16);
  bytes[at + 3] = static_cast<std::uint8_t>(bits >> 8);
  bytes[at + 4] = static_cast<std::uint8_t>(bits);
}

}  // namespace gaitcoach::testing
