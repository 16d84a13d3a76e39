#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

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
