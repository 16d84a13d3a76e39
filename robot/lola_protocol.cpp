#include "robot/lola_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <msgpack.hpp>
#include <string>

#include "robot/error.hpp"

namespace gaitcoach::robot {
namespace {

// Writes into a byte vector; msgpack::packer only needs write().
struct ByteSink {
  std::vector<std::uint8_t>* bytes;
  void write(const char* data, std::size_t size) {
    bytes->insert(bytes->end(), reinterpret_cast<const std::uint8_t*>(data),
                  reinterpret_cast<const std::uint8_t*>(data) + size);
  }
};
using Packer = msgpack::packer<ByteSink>;

void pack_key(Packer& p, std::string_view key) {
  p.pack_str(static_cast<std::uint32_t>(key.size()));
  p.pack_str_body(key.data(), static_cast<std::uint32_t>(key.size()));
}

// msgpack-cxx 4's pack_float writes integral values (0.0f, 1.0f) as integers, which would
// change the message's size and type; LoLA's floats are always float32.
void pack_float32(ByteSink& sink, float value) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  const char bytes[5] = {static_cast<char>(0xca), static_cast<char>(bits >> 24),
                         static_cast<char>(bits >> 16), static_cast<char>(bits >> 8),
                         static_cast<char>(bits)};
  sink.write(bytes, sizeof(bytes));
}

template <std::size_t N>
void pack_floats(Packer& p, ByteSink& sink, std::string_view key,
                 const std::array<float, N>& values) {
  pack_key(p, key);
  p.pack_array(N);
  for (float v : values) pack_float32(sink, v);
}

// Bounds the decoder's allocations: without them a 5-byte array header may claim 2^32 entries.
// Depth 3 is map -> array -> element.
msgpack::unpack_limit decode_limit() {
  return msgpack::unpack_limit(/*array=*/32, /*map=*/16, /*str=*/256, /*bin=*/0, /*ext=*/0,
                               /*depth=*/3);
}

std::string_view type_name(msgpack::type::object_type type) {
  switch (type) {
    case msgpack::type::NIL:
      return "nil";
    case msgpack::type::BOOLEAN:
      return "a bool";
    case msgpack::type::POSITIVE_INTEGER:
      return "a positive integer";
    case msgpack::type::NEGATIVE_INTEGER:
      return "a negative integer";
    case msgpack::type::FLOAT32:
      return "a float32";
    case msgpack::type::FLOAT64:
      return "a float64";
    case msgpack::type::STR:
      return "a string";
    case msgpack::type::BIN:
      return "binary data";
    case msgpack::type::ARRAY:
      return "an array";
    case msgpack::type::MAP:
      return "a map";
    case msgpack::type::EXT:
      return "an extension value";
  }
  return "an unknown value";
}

// Keys off the wire may be garbage; an error message shows at most 32 printable characters.
std::string printable(std::string_view text) {
  std::string out;
  for (char c : text.substr(0, 32)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (text.size() > 32) out += "...";
  return out;
}

enum class Element { kFloat32, kUint8, kString, kBool };

std::string_view element_name(Element e) {
  switch (e) {
    case Element::kFloat32:
      return "float32";
    case Element::kUint8:
      return "positive integer";
    case Element::kString:
      return "string";
    case Element::kBool:
      return "bool";
  }
  return "value";
}

// Where one key's array lands in the decoded message.
struct Field {
  std::string_view key;
  Element element;
  std::size_t length;
  float* floats = nullptr;
  std::uint8_t* uint8s = nullptr;
  std::string* const* strings = nullptr;
  bool* bools = nullptr;
  bool optional = false;
};

template <std::size_t N>
Field float_field(std::string_view key, std::array<float, N>& values) {
  return Field{key, Element::kFloat32, N, values.data()};
}

class Decoder {
 public:
  explicit Decoder(std::string_view what) : what_(what) {}

  LolaDecodeError error(LolaErrorKind kind, std::string_view key, const std::string& detail) const {
    std::string message = std::string(what_) + ": ";
    if (!key.empty()) message += "key \"" + printable(key) + "\" ";
    message += detail + ".";
    return LolaDecodeError{kind, printable(key), std::move(message)};
  }

  // Parses bytes as one map and fills fields; nullopt on success.
  std::optional<LolaDecodeError> decode(std::span<const std::uint8_t> bytes,
                                        std::span<Field> fields) const {
    msgpack::object_handle handle;
    std::size_t end = 0;
    try {
      handle = msgpack::unpack(reinterpret_cast<const char*>(bytes.data()), bytes.size(), end,
                               nullptr, nullptr, decode_limit());
    } catch (const msgpack::insufficient_bytes&) {
      return error(
          LolaErrorKind::kNotMsgpack, {},
          "the bytes end inside a MessagePack value (" + std::to_string(bytes.size()) + " bytes)");
    } catch (const std::exception& e) {
      return error(
          LolaErrorKind::kNotMsgpack, {},
          std::string("the bytes are not MessagePack within LoLA's limits (") + e.what() + ")");
    }
    const msgpack::object& root = handle.get();
    if (root.type != msgpack::type::MAP) {
      return error(
          LolaErrorKind::kNotAMap, {},
          std::string("the message is ") + std::string(type_name(root.type)) + ", expected a map");
    }
    std::vector<bool> seen(fields.size(), false);
    for (std::uint32_t i = 0; i < root.via.map.size; ++i) {
      const msgpack::object_kv& kv = root.via.map.ptr[i];
      if (kv.key.type != msgpack::type::STR) {
        return error(LolaErrorKind::kWrongType, {},
                     "map key " + std::to_string(i) + " is " + std::string(type_name(kv.key.type)) +
                         ", expected a string");
      }
      const std::string_view key(kv.key.via.str.ptr, kv.key.via.str.size);
      const auto it =
          std::find_if(fields.begin(), fields.end(), [&](const Field& f) { return f.key == key; });
      if (it == fields.end()) {
        return error(LolaErrorKind::kUnknownKey, key, "is not a LoLA key");
      }
      const std::size_t index = static_cast<std::size_t>(it - fields.begin());
      if (seen[index]) return error(LolaErrorKind::kDuplicateKey, key, "appears twice");
      seen[index] = true;
      if (auto e = read_field(kv.val, *it)) return e;
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (!seen[i] && !fields[i].optional) {
        return error(LolaErrorKind::kMissingKey, fields[i].key, "is missing");
      }
    }
    if (end != bytes.size()) {
      return error(
          LolaErrorKind::kWrongSize, {},
          "the map ends at byte " + std::to_string(end) + " of " + std::to_string(bytes.size()));
    }
    return std::nullopt;
  }

 private:
  std::optional<LolaDecodeError> read_field(const msgpack::object& value, const Field& f) const {
    const std::string expected =
        "an array of " + std::to_string(f.length) + " " + std::string(element_name(f.element));
    if (value.type != msgpack::type::ARRAY) {
      return error(LolaErrorKind::kWrongType, f.key,
                   "is " + std::string(type_name(value.type)) + ", expected " + expected);
    }
    if (value.via.array.size != f.length) {
      return error(LolaErrorKind::kWrongLength, f.key,
                   "has " + std::to_string(value.via.array.size) + " entries, expected " +
                       std::to_string(f.length));
    }
    for (std::size_t k = 0; k < f.length; ++k) {
      const msgpack::object& v = value.via.array.ptr[k];
      const std::string entry = "entry " + std::to_string(k);
      const auto wrong_type = [&] {
        return error(LolaErrorKind::kWrongType, f.key,
                     entry + " is " + std::string(type_name(v.type)) + ", expected a " +
                         std::string(element_name(f.element)));
      };
      switch (f.element) {
        case Element::kFloat32:
          if (v.type != msgpack::type::FLOAT32) return wrong_type();
          if (!std::isfinite(v.via.f64)) {
            return error(LolaErrorKind::kNotFinite, f.key,
                         entry + " is " + (std::isnan(v.via.f64) ? "NaN" : "infinite"));
          }
          f.floats[k] = static_cast<float>(v.via.f64);
          break;
        case Element::kUint8:
          if (v.type != msgpack::type::POSITIVE_INTEGER) return wrong_type();
          if (v.via.u64 > 255) {
            return error(LolaErrorKind::kWrongType, f.key,
                         entry + " is " + std::to_string(v.via.u64) + ", expected at most 255");
          }
          f.uint8s[k] = static_cast<std::uint8_t>(v.via.u64);
          break;
        case Element::kString:
          if (v.type != msgpack::type::STR) return wrong_type();
          f.strings[k]->assign(v.via.str.ptr, v.via.str.size);
          break;
        case Element::kBool:
          if (v.type != msgpack::type::BOOLEAN) return wrong_type();
          f.bools[k] = v.via.boolean;
          break;
      }
    }
    return std::nullopt;
  }

  std::string_view what_;
};

template <typename Message>
LolaDecoded<Message> failed(LolaDecodeError e) {
  LolaDecoded<Message> out;
  out.error = std::move(e);
  return out;
}

LolaDecodeError internal_error(std::string_view what, const char* detail) {
  return LolaDecodeError{
      LolaErrorKind::kNotMsgpack, {}, std::string(what) + ": decoding failed (" + detail + ")."};
}

constexpr std::string_view kSensorWhat = "LoLA sensor message";
constexpr std::string_view kActuatorWhat = "LoLA actuator message";

// Where a resynchronising stream may start again: a map header with the expected entry count,
// a fixstr key the protocol knows, then an array header.
template <std::size_t N>
bool map_starts_at(std::span<const std::uint8_t> b, std::size_t at,
                   std::span<const std::uint8_t> headers,
                   const std::array<std::string_view, N>& keys, bool* need_more) {
  *need_more = false;
  if (std::find(headers.begin(), headers.end(), b[at]) == headers.end()) return false;
  if (at + 1 >= b.size()) {
    *need_more = true;
    return false;
  }
  const std::uint8_t str_header = b[at + 1];
  if ((str_header & 0xe0) != 0xa0) return false;
  const std::size_t length = str_header & 0x1f;
  if (at + 2 + length >= b.size()) {
    *need_more = true;
    return false;
  }
  const std::string_view key(reinterpret_cast<const char*>(&b[at + 2]), length);
  if (std::find(keys.begin(), keys.end(), key) == keys.end()) return false;
  const std::uint8_t array_header = b[at + 2 + length];
  return (array_header & 0xf0) == 0x90 || array_header == 0xdc;
}

// Drops bytes up to the next map start at or after `from`. Returns true when one was found;
// otherwise keeps only the bytes that may begin a start still arriving.
template <std::size_t N>
bool resync(std::vector<std::uint8_t>& buffer, std::size_t from,
            std::span<const std::uint8_t> headers, const std::array<std::string_view, N>& keys) {
  const std::span<const std::uint8_t> b(buffer);
  for (std::size_t at = from; at < b.size(); ++at) {
    bool need_more = false;
    if (map_starts_at(b, at, headers, keys, &need_more)) {
      buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(at));
      return true;
    }
    if (need_more) {
      buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(at));
      return false;
    }
  }
  buffer.clear();
  return false;
}

constexpr std::array<std::uint8_t, 1> kSensorMapHeaders{0x8d};
constexpr std::array<std::uint8_t, 2> kActuatorMapHeaders{0x8a, 0x8b};

}  // namespace

std::string_view lola_error_kind_name(LolaErrorKind kind) {
  switch (kind) {
    case LolaErrorKind::kWrongSize:
      return "wrong size";
    case LolaErrorKind::kNotMsgpack:
      return "not MessagePack";
    case LolaErrorKind::kNotAMap:
      return "not a map";
    case LolaErrorKind::kMissingKey:
      return "missing key";
    case LolaErrorKind::kUnknownKey:
      return "unknown key";
    case LolaErrorKind::kDuplicateKey:
      return "duplicate key";
    case LolaErrorKind::kWrongLength:
      return "wrong array length";
    case LolaErrorKind::kWrongType:
      return "wrong type";
    case LolaErrorKind::kNotFinite:
      return "not finite";
  }
  return "unknown error";
}

std::vector<std::uint8_t> encode_lola_sensor_message(const LolaSensorMessage& m) {
  const auto& c = m.robot_config;
  const std::array<const std::string*, 4> config{&c.body_id, &c.body_version, &c.head_id,
                                                 &c.head_version};
  std::size_t config_chars = 0;
  for (const std::string* s : config) {
    if (s->size() > 31) {
      throw InputError("LoLA RobotConfig string \"" + *s +
                       "\" is longer than 31 characters; the 896-byte sensor message needs "
                       "short strings.");
    }
    config_chars += s->size();
  }
  if (config_chars != 50) {
    throw InputError("LoLA RobotConfig strings total " + std::to_string(config_chars) +
                     " characters; the 896-byte sensor message needs 50 (20-character ids, "
                     "5-character versions).");
  }
  for (std::size_t k = 0; k < m.status.size(); ++k) {
    if (m.status[k] > 127) {
      throw InputError("LoLA Status entry " + std::to_string(k) + " is " +
                       std::to_string(m.status[k]) + "; the sensor message needs 0..127.");
    }
  }

  std::vector<std::uint8_t> bytes;
  bytes.reserve(kLolaSensorMessageBytes);
  ByteSink sink{&bytes};
  Packer p(sink);
  p.pack_map(static_cast<std::uint32_t>(kLolaSensorKeys.size()));
  pack_floats(p, sink, "Stiffness", m.stiffness);
  pack_floats(p, sink, "Position", m.position_rad);
  pack_floats(p, sink, "Temperature", m.temperature_c);
  pack_floats(p, sink, "Current", m.current_a);
  pack_floats(p, sink, "Battery", m.battery);
  pack_floats(p, sink, "Accelerometer", m.accelerometer_raw_mps2);
  pack_floats(p, sink, "Gyroscope", m.gyroscope_radps);
  pack_floats(p, sink, "Angles", m.angles_rad);
  pack_floats(p, sink, "Sonar", m.sonar_m);
  pack_floats(p, sink, "FSR", m.fsr_kg);
  pack_floats(p, sink, "Touch", m.touch);
  pack_key(p, "Status");
  p.pack_array(static_cast<std::uint32_t>(m.status.size()));
  for (std::uint8_t s : m.status) p.pack_uint8(s);
  pack_key(p, "RobotConfig");
  p.pack_array(static_cast<std::uint32_t>(config.size()));
  for (const std::string* s : config) {
    p.pack_str(static_cast<std::uint32_t>(s->size()));
    p.pack_str_body(s->data(), static_cast<std::uint32_t>(s->size()));
  }
  return bytes;
}

std::vector<std::uint8_t> encode_lola_actuator_message(const LolaActuatorMessage& m) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(kLolaActuatorMessageBytes);
  ByteSink sink{&bytes};
  Packer p(sink);
  p.pack_map(m.sonar ? 11 : 10);
  pack_floats(p, sink, "Position", m.position_rad);
  pack_floats(p, sink, "Stiffness", m.stiffness);
  pack_floats(p, sink, "Chest", m.leds.chest);
  pack_floats(p, sink, "LEar", m.leds.l_ear);
  pack_floats(p, sink, "REar", m.leds.r_ear);
  pack_floats(p, sink, "LEye", m.leds.l_eye);
  pack_floats(p, sink, "REye", m.leds.r_eye);
  pack_floats(p, sink, "LFoot", m.leds.l_foot);
  pack_floats(p, sink, "RFoot", m.leds.r_foot);
  pack_floats(p, sink, "Skull", m.leds.skull);
  if (m.sonar) {
    pack_key(p, "Sonar");
    p.pack_array(2);
    for (bool on : *m.sonar) on ? p.pack_true() : p.pack_false();
  }
  return bytes;
}

LolaDecoded<LolaSensorMessage> decode_lola_sensor_message(std::span<const std::uint8_t> bytes) {
  const Decoder decoder(kSensorWhat);
  if (bytes.size() != kLolaSensorMessageBytes) {
    return failed<LolaSensorMessage>(decoder.error(LolaErrorKind::kWrongSize, {},
                                                   "it is " + std::to_string(bytes.size()) +
                                                       " bytes, expected " +
                                                       std::to_string(kLolaSensorMessageBytes)));
  }
  try {
    LolaSensorMessage m;
    auto& c = m.robot_config;
    std::array<std::string*, 4> config{&c.body_id, &c.body_version, &c.head_id, &c.head_version};
    std::array<Field, 13> fields{
        float_field("Stiffness", m.stiffness),
        float_field("Position", m.position_rad),
        float_field("Temperature", m.temperature_c),
        float_field("Current", m.current_a),
        float_field("Battery", m.battery),
        float_field("Accelerometer", m.accelerometer_raw_mps2),
        float_field("Gyroscope", m.gyroscope_radps),
        float_field("Angles", m.angles_rad),
        float_field("Sonar", m.sonar_m),
        float_field("FSR", m.fsr_kg),
        float_field("Touch", m.touch),
        Field{"Status", Element::kUint8, m.status.size(), nullptr, m.status.data()},
        Field{"RobotConfig", Element::kString, config.size(), nullptr, nullptr, config.data()},
    };
    if (auto e = decoder.decode(bytes, fields)) return failed<LolaSensorMessage>(std::move(*e));
    LolaDecoded<LolaSensorMessage> out;
    out.message = std::move(m);
    return out;
  } catch (const std::exception& e) {
    return failed<LolaSensorMessage>(internal_error(kSensorWhat, e.what()));
  }
}

LolaDecoded<LolaActuatorMessage> decode_lola_actuator_message(std::span<const std::uint8_t> bytes) {
  const Decoder decoder(kActuatorWhat);
  try {
    LolaActuatorMessage m;
    std::array<bool, 2> sonar{};
    Field sonar_field{"Sonar", Element::kBool, 2, nullptr, nullptr, nullptr, sonar.data()};
    sonar_field.optional = true;
    std::array<Field, 11> fields{
        float_field("Position", m.position_rad),
        float_field("Stiffness", m.stiffness),
        float_field("Chest", m.leds.chest),
        float_field("LEar", m.leds.l_ear),
        float_field("REar", m.leds.r_ear),
        float_field("LEye", m.leds.l_eye),
        float_field("REye", m.leds.r_eye),
        float_field("LFoot", m.leds.l_foot),
        float_field("RFoot", m.leds.r_foot),
        float_field("Skull", m.leds.skull),
        sonar_field,
    };
    if (auto e = decoder.decode(bytes, fields)) return failed<LolaActuatorMessage>(std::move(*e));
    // The keys and element types are right; a size other than the canonical one means a
    // non-canonical encoding (e.g. float64 or wide headers) that a robot would not accept.
    const bool has_sonar = bytes.size() > 0 && bytes[0] == 0x8b;
    const std::size_t expected =
        has_sonar ? kLolaActuatorMessageBytes : kLolaActuatorMessageBytesWithoutSonar;
    if (bytes.size() != expected) {
      return failed<LolaActuatorMessage>(decoder.error(LolaErrorKind::kWrongSize, {},
                                                       "it is " + std::to_string(bytes.size()) +
                                                           " bytes, expected " +
                                                           std::to_string(expected)));
    }
    if (has_sonar) m.sonar = sonar;
    LolaDecoded<LolaActuatorMessage> out;
    out.message = std::move(m);
    return out;
  } catch (const std::exception& e) {
    return failed<LolaActuatorMessage>(internal_error(kActuatorWhat, e.what()));
  }
}

void LolaSensorStream::append(std::span<const std::uint8_t> bytes) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

std::optional<LolaDecoded<LolaSensorMessage>> LolaSensorStream::next() {
  if (resyncing_) {
    if (!resync(buffer_, 0, kSensorMapHeaders, kLolaSensorKeys)) return std::nullopt;
    resyncing_ = false;
  }
  if (buffer_.size() < kLolaSensorMessageBytes) return std::nullopt;
  auto decoded = decode_lola_sensor_message(std::span(buffer_).first(kLolaSensorMessageBytes));
  if (decoded.ok()) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + kLolaSensorMessageBytes);
  } else {
    resyncing_ = !resync(buffer_, 1, kSensorMapHeaders, kLolaSensorKeys);
  }
  return decoded;
}

void LolaActuatorStream::append(std::span<const std::uint8_t> bytes) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

std::optional<LolaDecoded<LolaActuatorMessage>> LolaActuatorStream::next() {
  if (resyncing_) {
    if (!resync(buffer_, 0, kActuatorMapHeaders, kLolaActuatorKeys)) return std::nullopt;
    resyncing_ = false;
  }
  if (buffer_.empty()) return std::nullopt;
  const Decoder decoder(kActuatorWhat);
  const auto garbage = [&](LolaDecodeError e) {
    resyncing_ = !resync(buffer_, 1, kActuatorMapHeaders, kLolaActuatorKeys);
    return failed<LolaActuatorMessage>(std::move(e));
  };
  if (buffer_[0] != 0x8a && buffer_[0] != 0x8b) {
    return garbage(decoder.error(LolaErrorKind::kNotAMap, {},
                                 "the stream does not start with a map of 10 or 11 keys"));
  }
  const std::size_t window = std::min(buffer_.size(), kLolaActuatorMessageBytes);
  std::size_t end = 0;
  try {
    msgpack::unpack(reinterpret_cast<const char*>(buffer_.data()), window, end, nullptr, nullptr,
                    decode_limit());
  } catch (const msgpack::insufficient_bytes&) {
    if (buffer_.size() < kLolaActuatorMessageBytes) return std::nullopt;
    return garbage(decoder.error(
        LolaErrorKind::kWrongSize, {},
        "the map is longer than " + std::to_string(kLolaActuatorMessageBytes) + " bytes"));
  } catch (const std::exception& e) {
    return garbage(decoder.error(
        LolaErrorKind::kNotMsgpack, {},
        std::string("the bytes are not MessagePack within LoLA's limits (") + e.what() + ")"));
  }
  auto decoded = decode_lola_actuator_message(std::span(buffer_).first(end));
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(end));
  return decoded;
}

}  // namespace gaitcoach::robot
