#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "robot/error.hpp"
#include "robot/io/fnv1a.hpp"
#include "robot/io/json_file.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;

// The published test vector, and the value the random streams have always had for "servo":
// a change of either basis would change every seeded world.
static_assert(fnv1a("a", kFnv1aOffsetBasis) == 0xaf63dc4c8601ec8cull);
static_assert(fnv1a("servo") == 0xb31a08fd23758c64ull);
static_assert(fnv1a("") == kSeedFnvBasis);

TEST(Fnv1a, ADoubleIsHashedAsItsEightBytesLeastSignificantFirst) {
  Fnv1a by_value;
  by_value.add(1.5);
  Fnv1a by_bytes;
  const auto bits = std::bit_cast<std::uint64_t>(1.5);
  for (int k = 0; k < 8; ++k) by_bytes.add_byte(static_cast<unsigned char>(bits >> (8 * k)));
  EXPECT_EQ(by_value.value(), by_bytes.value());
}

TEST(JsonFile, AnIntegerFieldIsAWholeNumberInItsTypesRangeOrAClearError) {
  const auto j = nlohmann::json::parse(
      R"({"a": 1001, "b": 1001.0, "c": 1e26, "d": -1, "e": 1.5, "f": "7", "g": 4294967300})");
  EXPECT_EQ(json_field<std::uint64_t>(j, "a", "f.json"), 1001u);
  EXPECT_EQ(json_field<std::uint64_t>(j, "b", "f.json"), 1001u);
  EXPECT_EQ(json_field<long>(j, "d", "f.json"), -1);
  // A float beyond the range (undefined behaviour as a plain cast), a negative number for an
  // unsigned type, a fraction, a string, an integer beyond int: each refused, naming the field.
  for (const auto& [key, message] : std::vector<std::pair<const char*, std::string>>{
           {"c", "f.json: field \"c\" = 1e+26 is not a whole number from 0 to"},
           {"d", "f.json: field \"d\" = -1 is not a whole number from 0 to"},
           {"e", "f.json: field \"e\" = 1.5 is not a whole number"},
           {"f", "f.json: field \"f\" has the wrong type"}}) {
    try {
      json_field<std::uint64_t>(j, key, "f.json");
      ADD_FAILURE() << key << " was read";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(message)) << key;
    }
  }
  EXPECT_THROW(json_field<int>(j, "g", "f.json"), InputError);
  EXPECT_EQ(json_field<long>(j, "g", "f.json"), 4294967300L);
}

TEST(JsonFile, MissingAndBrokenFilesNameThePathAndTheProblem) {
  const auto dir = testing::temp_dir("json_file");
  try {
    read_json_file(dir / "none.json", "not a run folder?");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "none.json").string() + ": missing (not a run folder?)");
  }
  std::ofstream(dir / "broken.json") << "{ nope";
  try {
    read_json_file(dir / "broken.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir / "broken.json").string() + ": not valid JSON: "));
  }
  std::ofstream(dir / "good.json") << R"({"a": [1, 2.5]})";
  EXPECT_EQ(read_json_file(dir / "good.json")["a"][1].get<double>(), 2.5);
}

}  // namespace
}  // namespace gaitcoach
