#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <msgpack.hpp>
#include <random>
#include <set>

#include "robot/error.hpp"
#include "robot/lola_protocol.hpp"
#include "tests/robot/lola_test_messages.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::actuator_entries;
using testing::distinct_actuator_message;
using testing::distinct_sensor_message;
using testing::floats;
using testing::pack_map;
using testing::sensor_entries;
using testing::set_entry;

// What a reader that knows only MessagePack sees: key -> (entries, element types).
struct Shape {
  std::size_t entries = 0;
  std::set<msgpack::type::object_type> types;
};
std::map<std::string, Shape> shape_of(const std::vector<std::uint8_t>& bytes) {
  std::size_t end = 0;
  auto handle = msgpack::unpack(reinterpret_cast<const char*>(bytes.data()), bytes.size(), end);
  EXPECT_EQ(end, bytes.size());
  const msgpack::object& root = handle.get();
  EXPECT_EQ(root.type, msgpack::type::MAP);
  std::map<std::string, Shape> out;
  for (std::uint32_t i = 0; i < root.via.map.size; ++i) {
    const auto& kv = root.via.map.ptr[i];
    Shape& s = out[kv.key.as<std::string>()];
    s.entries = kv.val.via.array.size;
    for (std::uint32_t k = 0; k < kv.val.via.array.size; ++k) {
      s.types.insert(kv.val.via.array.ptr[k].type);
    }
  }
  return out;
}

TEST(LolaProtocol, SensorMessageIs896BytesWithTheDocumented13Keys) {
  const auto bytes = encode_lola_sensor_message(distinct_sensor_message());
  EXPECT_EQ(bytes.size(), 896u);
  const auto shape = shape_of(bytes);
  const std::map<std::string, std::size_t> documented{
      {"Stiffness", 25},    {"Position", 25}, {"Temperature", 25}, {"Current", 25}, {"Battery", 4},
      {"Accelerometer", 3}, {"Gyroscope", 3}, {"Angles", 2},       {"Sonar", 2},    {"FSR", 8},
      {"Touch", 14},        {"Status", 25},   {"RobotConfig", 4}};
  ASSERT_EQ(shape.size(), documented.size());
  for (const auto& [key, entries] : documented) {
    ASSERT_TRUE(shape.count(key)) << key;
    EXPECT_EQ(shape.at(key).entries, entries) << key;
  }
  const std::set<msgpack::type::object_type> float32{msgpack::type::FLOAT32};
  for (const auto& [key, s] : shape) {
    if (key == "Status") {
      EXPECT_EQ(s.types, std::set{msgpack::type::POSITIVE_INTEGER});
    } else if (key == "RobotConfig") {
      EXPECT_EQ(s.types, std::set{msgpack::type::STR});
    } else {
      EXPECT_EQ(s.types, float32) << key << " must be float32 on the wire";
    }
  }
}

TEST(LolaProtocol, IntegralFloatsStayFloat32SoTheSizeNeverChanges) {
  // All zeros and ones: values a general MessagePack packer would shrink to integers.
  LolaSensorMessage zeros;
  zeros.touch.fill(1.0f);
  EXPECT_EQ(encode_lola_sensor_message(zeros).size(), kLolaSensorMessageBytes);
  const auto decoded = decode_lola_sensor_message(encode_lola_sensor_message(zeros));
  ASSERT_TRUE(decoded.ok()) << decoded.error.message;
  EXPECT_EQ(*decoded.message, zeros);
  LolaActuatorMessage still;
  still.sonar = std::array<bool, 2>{false, true};
  EXPECT_EQ(encode_lola_actuator_message(still).size(), kLolaActuatorMessageBytes);
}

TEST(LolaProtocol, ActuatorMessageIs786BytesWithTheDocumented11Keys) {
  auto m = distinct_actuator_message();
  const auto bytes = encode_lola_actuator_message(m);
  EXPECT_EQ(bytes.size(), 786u);
  const auto shape = shape_of(bytes);
  const std::map<std::string, std::size_t> documented{
      {"Position", 25}, {"Stiffness", 25}, {"Chest", 3}, {"LEar", 10},  {"REar", 10}, {"LEye", 24},
      {"REye", 24},     {"LFoot", 3},      {"RFoot", 3}, {"Skull", 12}, {"Sonar", 2}};
  ASSERT_EQ(shape.size(), documented.size());
  for (const auto& [key, entries] : documented) {
    ASSERT_TRUE(shape.count(key)) << key;
    EXPECT_EQ(shape.at(key).entries, entries) << key;
    const auto expected_type = key == "Sonar" ? msgpack::type::BOOLEAN : msgpack::type::FLOAT32;
    EXPECT_EQ(shape.at(key).types, std::set{expected_type}) << key;
  }
  m.sonar.reset();
  EXPECT_EQ(encode_lola_actuator_message(m).size(), kLolaActuatorMessageBytesWithoutSonar);
}

TEST(LolaProtocol, SensorMessageRoundTrips) {
  const auto m = distinct_sensor_message();
  const auto decoded = decode_lola_sensor_message(encode_lola_sensor_message(m));
  ASSERT_TRUE(decoded.ok()) << decoded.error.message;
  EXPECT_EQ(*decoded.message, m);
}

TEST(LolaProtocol, ActuatorMessageRoundTripsWithAndWithoutSonar) {
  auto m = distinct_actuator_message();
  auto decoded = decode_lola_actuator_message(encode_lola_actuator_message(m));
  ASSERT_TRUE(decoded.ok()) << decoded.error.message;
  EXPECT_EQ(*decoded.message, m);
  m.sonar.reset();
  decoded = decode_lola_actuator_message(encode_lola_actuator_message(m));
  ASSERT_TRUE(decoded.ok()) << decoded.error.message;
  EXPECT_EQ(*decoded.message, m);
}

TEST(LolaProtocol, DecoderAcceptsKeysInAnyOrder) {
  auto entries = sensor_entries();
  std::reverse(entries.begin(), entries.end());
  const auto decoded = decode_lola_sensor_message(pack_map(entries));
  EXPECT_TRUE(decoded.ok()) << decoded.error.message;
}

void expect_error(const LolaDecoded<LolaSensorMessage>& d, LolaErrorKind kind,
                  const std::string& key, const std::string& words) {
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error.kind, kind) << d.error.message;
  EXPECT_EQ(d.error.key, key) << d.error.message;
  EXPECT_NE(d.error.message.find(words), std::string::npos) << d.error.message;
  if (!key.empty()) {
    EXPECT_NE(d.error.message.find("\"" + key + "\""), std::string::npos) << d.error.message;
  }
}

TEST(LolaProtocol, WrongTotalSizeIsAnError) {
  auto bytes = encode_lola_sensor_message(distinct_sensor_message());
  const std::vector<std::uint8_t> shorter(bytes.begin(), bytes.end() - 1);
  expect_error(decode_lola_sensor_message(shorter), LolaErrorKind::kWrongSize, "",
               "895 bytes, expected 896");
  auto longer = bytes;
  longer.push_back(0);
  expect_error(decode_lola_sensor_message(longer), LolaErrorKind::kWrongSize, "", "897 bytes");
  expect_error(decode_lola_sensor_message({}), LolaErrorKind::kWrongSize, "", "0 bytes");
  // A well-formed map that ends early, the rest padding.
  auto entries = sensor_entries();
  set_entry(entries, "RobotConfig", testing::strings({"short", "6.0.0", "short", "6.0.0"}));
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kWrongSize, "",
               "ends at byte 866 of 896");
}

TEST(LolaProtocol, MissingKeyIsAnError) {
  auto entries = sensor_entries();
  testing::remove_entry(entries, "Gyroscope");
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kMissingKey,
               "Gyroscope", "missing");
}

TEST(LolaProtocol, UnknownAndDuplicateKeysAreErrors) {
  auto entries = sensor_entries();
  entries[1].key = "Positiom";
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kUnknownKey,
               "Positiom", "not a LoLA key");
  entries = sensor_entries(/*shorter_by=*/1);  // "Stiffness" is a byte longer than "Position"
  entries[1].key = "Stiffness";
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kDuplicateKey,
               "Stiffness", "twice");
}

TEST(LolaProtocol, WrongArrayLengthIsAnError) {
  auto entries = sensor_entries();
  set_entry(entries, "Position", floats(24));
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kWrongLength,
               "Position", "has 24 entries, expected 25");
}

TEST(LolaProtocol, WrongTypeIsAnError) {
  auto entries = sensor_entries();
  set_entry(entries, "FSR", [](testing::Writer& w) {
    w.pack.pack_array(8);
    for (int i = 0; i < 8; ++i) w.pack.pack_uint8(1);
  });
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kWrongType, "FSR",
               "entry 0 is a positive integer, expected a float32");

  entries = sensor_entries();
  set_entry(entries, "Angles", [](testing::Writer& w) { w.pack.pack(std::string("flat")); });
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kWrongType,
               "Angles", "is a string, expected an array of 2 float32");

  entries = sensor_entries(/*shorter_by=*/16);  // four float64 take 16 bytes more
  set_entry(entries, "Battery", [](testing::Writer& w) {
    w.pack.pack_array(4);
    for (int i = 0; i < 4; ++i) w.pack.pack_double(0.5);
  });
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kWrongType,
               "Battery", "float64");

  entries = sensor_entries();
  set_entry(entries, "RobotConfig", floats(4));
  expect_error(decode_lola_sensor_message(pack_map(entries, 896)), LolaErrorKind::kWrongType,
               "RobotConfig", "expected a string");

  expect_error(decode_lola_sensor_message(pack_map({}, 896)), LolaErrorKind::kMissingKey,
               "Stiffness", "missing");
  std::vector<std::uint8_t> array(896, 0);
  array[0] = 0x90;  // an empty array, then padding
  expect_error(decode_lola_sensor_message(array), LolaErrorKind::kNotAMap, "",
               "is an array, expected a map");
}

TEST(LolaProtocol, NanAndInfinityAreErrors) {
  auto m = distinct_sensor_message();
  m.gyroscope_radps[1] = 1234.5f;  // a marker to find on the wire
  auto bytes = encode_lola_sensor_message(m);
  const std::size_t at = testing::find_float(bytes, 1234.5f);
  testing::put_float_bits(bytes, at, 0x7fc00000u);
  expect_error(decode_lola_sensor_message(bytes), LolaErrorKind::kNotFinite, "Gyroscope",
               "entry 1 is NaN");
  testing::put_float_bits(bytes, at, 0xff800000u);
  expect_error(decode_lola_sensor_message(bytes), LolaErrorKind::kNotFinite, "Gyroscope",
               "entry 1 is infinite");
}

TEST(LolaProtocol, BytesThatAreNotMessagePackAreAnError) {
  const std::vector<std::uint8_t> reserved(896, 0xc1);  // 0xc1 is never used by MessagePack
  expect_error(decode_lola_sensor_message(reserved), LolaErrorKind::kNotMsgpack, "", "");
  // A header claiming four billion entries must not make the decoder allocate them.
  std::vector<std::uint8_t> huge(896, 0);
  huge[0] = 0xdf;
  huge[1] = huge[2] = huge[3] = huge[4] = 0xff;
  expect_error(decode_lola_sensor_message(huge), LolaErrorKind::kNotMsgpack, "", "");
}

TEST(LolaProtocol, ActuatorDecoderIsStrictToo) {
  auto entries = actuator_entries();
  testing::remove_entry(entries, "LEye");
  auto d = decode_lola_actuator_message(pack_map(entries));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error.kind, LolaErrorKind::kMissingKey);
  EXPECT_EQ(d.error.key, "LEye");

  entries = actuator_entries();
  set_entry(entries, "Skull", floats(11));
  d = decode_lola_actuator_message(pack_map(entries));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error.kind, LolaErrorKind::kWrongLength);
  EXPECT_EQ(d.error.key, "Skull");

  entries = actuator_entries();
  set_entry(entries, "Stiffness", floats(25, std::numeric_limits<float>::quiet_NaN()));
  d = decode_lola_actuator_message(pack_map(entries));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error.kind, LolaErrorKind::kNotFinite);
  EXPECT_EQ(d.error.key, "Stiffness");

  entries = actuator_entries();
  set_entry(entries, "Sonar", floats(2));
  d = decode_lola_actuator_message(pack_map(entries));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error.kind, LolaErrorKind::kWrongType);
  EXPECT_EQ(d.error.key, "Sonar");

  auto bytes = encode_lola_actuator_message(distinct_actuator_message());
  bytes.push_back(0);
  d = decode_lola_actuator_message(bytes);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error.kind, LolaErrorKind::kWrongSize);
}

TEST(LolaProtocol, RandomAndCorruptedBytesNeverCrash) {
  std::mt19937_64 rng(20240611);
  std::uniform_int_distribution<int> byte(0, 255);
  const auto valid = encode_lola_sensor_message(distinct_sensor_message());
  const auto valid_actuator = encode_lola_actuator_message(distinct_actuator_message());
  int rejected = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    auto bytes = valid;
    auto actuator = valid_actuator;
    const int flips = 1 + trial % 8;
    for (int f = 0; f < flips; ++f) {
      bytes[std::uniform_int_distribution<std::size_t>(0, bytes.size() - 1)(rng)] =
          static_cast<std::uint8_t>(byte(rng));
      actuator[std::uniform_int_distribution<std::size_t>(0, actuator.size() - 1)(rng)] =
          static_cast<std::uint8_t>(byte(rng));
    }
    const auto d = decode_lola_sensor_message(bytes);
    if (!d.ok()) {
      ++rejected;
      EXPECT_FALSE(d.error.message.empty());
    }
    const auto a = decode_lola_actuator_message(actuator);
    if (!a.ok()) {
      EXPECT_FALSE(a.error.message.empty());
    }
  }
  EXPECT_GT(rejected, 0);
}

TEST(LolaProtocol, EncoderRefusesWhatCannotMake896Bytes) {
  auto m = distinct_sensor_message();
  m.robot_config.body_id = "SHORT";
  EXPECT_THROW(encode_lola_sensor_message(m), InputError);
  m = distinct_sensor_message();
  m.status[3] = 200;
  EXPECT_THROW(encode_lola_sensor_message(m), InputError);
}

// --- streams ---

TEST(LolaSensorStream, TornMessageIsReassembled) {
  const auto m = distinct_sensor_message();
  const auto bytes = encode_lola_sensor_message(m);
  LolaSensorStream stream;
  for (std::size_t i = 0; i + 1 < bytes.size(); ++i) {
    stream.append(std::span(bytes).subspan(i, 1));
    ASSERT_FALSE(stream.next().has_value()) << "a message after " << i + 1 << " bytes";
  }
  stream.append(std::span(bytes).last(1));
  const auto decoded = stream.next();
  ASSERT_TRUE(decoded.has_value());
  ASSERT_TRUE(decoded->ok()) << decoded->error.message;
  EXPECT_EQ(*decoded->message, m);
  EXPECT_FALSE(stream.next().has_value());
  EXPECT_EQ(stream.buffered_bytes(), 0u);
}

TEST(LolaSensorStream, TwoMessagesInOneReadGiveTwo) {
  auto m = distinct_sensor_message();
  auto bytes = encode_lola_sensor_message(m);
  m.position_rad[0] = 0.125f;
  const auto second = encode_lola_sensor_message(m);
  bytes.insert(bytes.end(), second.begin(), second.begin() + 500);
  LolaSensorStream stream;
  stream.append(bytes);
  ASSERT_TRUE(stream.next().value().ok());
  EXPECT_FALSE(stream.next().has_value());
  stream.append(std::span(second).subspan(500));
  const auto d = stream.next();
  ASSERT_TRUE(d && d->ok());
  EXPECT_EQ(d->message->position_rad[0], 0.125f);
}

TEST(LolaSensorStream, GarbageGivesOneErrorThenTheStreamResynchronises) {
  const auto m = distinct_sensor_message();
  const auto valid = encode_lola_sensor_message(m);
  std::vector<std::uint8_t> bytes(300, 0xc1);
  bytes.insert(bytes.end(), valid.begin(), valid.end());
  bytes.insert(bytes.end(), valid.begin(), valid.end());
  LolaSensorStream stream;
  stream.append(bytes);
  const auto first = stream.next();
  ASSERT_TRUE(first.has_value());
  EXPECT_FALSE(first->ok());
  for (int i = 0; i < 2; ++i) {
    const auto d = stream.next();
    ASSERT_TRUE(d.has_value()) << i;
    ASSERT_TRUE(d->ok()) << d->error.message;
    EXPECT_EQ(*d->message, m);
  }
  EXPECT_FALSE(stream.next().has_value());
}

TEST(LolaSensorStream, ACorruptMessageCostsOnlyItself) {
  auto m = distinct_sensor_message();
  m.touch[2] = 4321.0f;
  auto bad = encode_lola_sensor_message(m);
  testing::put_float_bits(bad, testing::find_float(bad, 4321.0f), 0x7fc00000u);
  const auto good = encode_lola_sensor_message(distinct_sensor_message());
  LolaSensorStream stream;
  stream.append(bad);
  const auto e = stream.next();
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->error.kind, LolaErrorKind::kNotFinite);
  EXPECT_FALSE(stream.next().has_value());
  // The good message arrives in pieces while the stream is looking for a start.
  stream.append(std::span(good).first(10));
  EXPECT_FALSE(stream.next().has_value());
  stream.append(std::span(good).subspan(10));
  const auto d = stream.next();
  ASSERT_TRUE(d && d->ok());
}

TEST(LolaActuatorStream, SplitsMessagesOfBothSizesAndSkipsGarbage) {
  auto with_sonar = distinct_actuator_message();
  auto without = with_sonar;
  without.sonar.reset();
  const auto a = encode_lola_actuator_message(with_sonar);
  const auto b = encode_lola_actuator_message(without);
  std::vector<std::uint8_t> bytes(a);
  bytes.insert(bytes.end(), 37, 0xc1);
  bytes.insert(bytes.end(), b.begin(), b.end());
  bytes.insert(bytes.end(), a.begin(), a.end());
  LolaActuatorStream stream;
  // Fed in uneven pieces to tear messages at arbitrary places.
  std::vector<LolaDecoded<LolaActuatorMessage>> out;
  for (std::size_t at = 0; at < bytes.size(); at += 97) {
    stream.append(std::span(bytes).subspan(at, std::min<std::size_t>(97, bytes.size() - at)));
    while (auto d = stream.next()) out.push_back(std::move(*d));
  }
  ASSERT_EQ(out.size(), 4u);
  ASSERT_TRUE(out[0].ok());
  EXPECT_EQ(*out[0].message, with_sonar);
  EXPECT_FALSE(out[1].ok());
  ASSERT_TRUE(out[2].ok()) << out[2].error.message;
  EXPECT_EQ(*out[2].message, without);
  ASSERT_TRUE(out[3].ok());
  EXPECT_EQ(*out[3].message, with_sonar);
}

TEST(LolaActuatorStream, AnEndlessValueIsGarbageNotAWait) {
  // A string header claiming 4 GB would make a naive framer wait forever.
  std::vector<std::uint8_t> bytes{0x8b, 0xa8, 'P',  'o',  's',  'i',  't', 'i',
                                  'o',  'n',  0xdb, 0x7f, 0xff, 0xff, 0xff};
  bytes.resize(kLolaActuatorMessageBytes + 10, 0x20);
  LolaActuatorStream stream;
  stream.append(bytes);
  const auto d = stream.next();
  ASSERT_TRUE(d.has_value());
  EXPECT_FALSE(d->ok());
}

}  // namespace
}  // namespace gaitcoach
