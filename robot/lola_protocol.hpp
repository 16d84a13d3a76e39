#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "robot/joints.hpp"

namespace gaitcoach::robot {

// The Nao V6's LoLA wire format (nao-facts.md): one MessagePack map per cycle each way, string
// keys, array values, floats as float32. These are pure functions over bytes; the sockets live in
// lola_client.hpp and lola_server.hpp.

// The V6 sends a sensor message every 12 ms (occasionally 13).
inline constexpr double kLolaCycleS = 0.012;
inline constexpr std::size_t kLolaSensorMessageBytes = 896;
inline constexpr std::size_t kLolaActuatorMessageBytes = 786;
// Sonar is the one optional actuator key; without it the map is 9 bytes shorter.
inline constexpr std::size_t kLolaActuatorMessageBytesWithoutSonar = 777;

inline constexpr std::array<std::string_view, 13> kLolaSensorKeys{
    "Stiffness", "Position", "Temperature", "Current", "Battery", "Accelerometer", "Gyroscope",
    "Angles",    "Sonar",    "FSR",         "Touch",   "Status",  "RobotConfig"};
inline constexpr std::array<std::string_view, 11> kLolaActuatorKeys{
    "Position", "Stiffness", "Chest", "LEar",  "REar", "LEye",
    "REye",     "LFoot",     "RFoot", "Skull", "Sonar"};

template <typename T>
using LolaJointArray = std::array<T, kLolaJointCount>;

// RobotConfig: BodyId, BodyVersion, HeadId, HeadVersion. A real V6 sends 20-character ids and
// "6.0.0" versions, which is what makes its sensor message exactly 896 bytes.
struct LolaRobotConfig {
  std::string body_id = "GAITCOACHSIMBODY0001";
  std::string body_version = "6.0.0";
  std::string head_id = "GAITCOACHSIMHEAD0001";
  std::string head_version = "6.0.0";
  bool operator==(const LolaRobotConfig&) const = default;
};

// Robot -> client, in LoLA's own order, units and signs (the accelerometer reads about -9.8 on z
// when upright). Joint arrays are in LoLA order (joint_from_lola).
struct LolaSensorMessage {
  LolaJointArray<float> stiffness{};
  LolaJointArray<float> position_rad{};
  LolaJointArray<float> temperature_c{};
  LolaJointArray<float> current_a{};
  std::array<float, 4> battery{};  // charge 0..1, status, current A, temperature C
  std::array<float, 3> accelerometer_raw_mps2{};
  std::array<float, 3> gyroscope_radps{};
  std::array<float, 2> angles_rad{};  // AngleX (roll), AngleY (pitch)
  std::array<float, 2> sonar_m{};
  std::array<float, 8> fsr_kg{};  // left FL, FR, RL, RR, then right FL, FR, RL, RR
  std::array<float, 14> touch{};
  LolaJointArray<std::uint8_t> status{};  // joint temperature status 0..3
  LolaRobotConfig robot_config{};
  bool operator==(const LolaSensorMessage&) const = default;
};

// The LED intensities (0..1) of one actuator message. Eyes are 8 red, then 8 green, then 8 blue;
// chest and feet are red, green, blue.
struct LolaLeds {
  std::array<float, 3> chest{};
  std::array<float, 10> l_ear{};
  std::array<float, 10> r_ear{};
  std::array<float, 24> l_eye{};
  std::array<float, 24> r_eye{};
  std::array<float, 3> l_foot{};
  std::array<float, 3> r_foot{};
  std::array<float, 12> skull{};
  bool operator==(const LolaLeds&) const = default;
};

// Client -> robot.
struct LolaActuatorMessage {
  LolaJointArray<float> position_rad{};
  LolaJointArray<float> stiffness{};
  LolaLeds leds{};
  std::optional<std::array<bool, 2>> sonar{};  // left, right emitter on
  bool operator==(const LolaActuatorMessage&) const = default;
};

enum class LolaErrorKind : std::uint8_t {
  kWrongSize,   // not 896 (786/777) bytes, or the map ends before the last byte
  kNotMsgpack,  // the bytes are not one well-formed MessagePack value within the limits
  kNotAMap,     // the top-level value is not a map
  kMissingKey,
  kUnknownKey,
  kDuplicateKey,
  kWrongLength,  // an array with the wrong number of entries
  kWrongType,    // a key or value of the wrong MessagePack type
  kNotFinite,    // NaN or infinity
};
std::string_view lola_error_kind_name(LolaErrorKind kind);

struct LolaDecodeError {
  LolaErrorKind kind = LolaErrorKind::kNotMsgpack;
  std::string key;      // the offending key; empty when the whole message is at fault
  std::string message;  // one sentence naming the key and what was wrong
};

// A decoded message, or why there is none. Decoding never throws.
template <typename Message>
struct LolaDecoded {
  std::optional<Message> message;
  LolaDecodeError error;  // meaningful only when !message
  bool ok() const { return message.has_value(); }
};

// Throws InputError when the message cannot make the 896 bytes a robot sends: the RobotConfig
// strings must total 50 characters, each at most 31, and every Status at most 127.
std::vector<std::uint8_t> encode_lola_sensor_message(const LolaSensorMessage& message);
std::vector<std::uint8_t> encode_lola_actuator_message(const LolaActuatorMessage& message);

// Strict: exactly the documented keys (Sonar optional on the actuator side), array lengths,
// float32 / positive integer / string / bool element types, finite floats, and the documented
// total size.
LolaDecoded<LolaSensorMessage> decode_lola_sensor_message(std::span<const std::uint8_t> bytes);
LolaDecoded<LolaActuatorMessage> decode_lola_actuator_message(std::span<const std::uint8_t> bytes);

// A byte stream cut into sensor messages: fixed 896-byte frames, as the robot sends them. A torn
// message waits for its remaining bytes. After a bad frame the stream resynchronises on the next
// byte pattern that starts a sensor map (map header, known key, array header), so one burst of
// garbage yields one error, not one per 896 bytes.
class LolaSensorStream {
 public:
  void append(std::span<const std::uint8_t> bytes);
  // The next message or error; nullopt when more bytes are needed.
  std::optional<LolaDecoded<LolaSensorMessage>> next();
  std::size_t buffered_bytes() const { return buffer_.size(); }

 private:
  std::vector<std::uint8_t> buffer_;
  bool resyncing_ = false;
};

// A byte stream cut into actuator messages. Their length depends on the optional Sonar key, so
// each one is delimited by its MessagePack structure, bounded by kLolaActuatorMessageBytes;
// garbage is skipped as in LolaSensorStream.
class LolaActuatorStream {
 public:
  void append(std::span<const std::uint8_t> bytes);
  std::optional<LolaDecoded<LolaActuatorMessage>> next();
  std::size_t buffered_bytes() const { return buffer_.size(); }

 private:
  std::vector<std::uint8_t> buffer_;
  bool resyncing_ = false;
};

}  // namespace gaitcoach::robot
