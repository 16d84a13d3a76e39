#include "reports/junit_xml.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"
#include "tests/support/xml_parse.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;

JUnitSuite suite_with_every_kind() {
  JUnitSuite s;
  s.name = "nightly.yaml";
  s.timestamp = "2024-05-01T02:00:00";
  JUnitCase pass{"nightly.yaml", "zmp-open-loop", 12.5, {}, {}, {}, "~: median 812 -> 815 cm"};
  JUnitCase fail{"nightly.yaml",
                 "sine-open-loop",
                 7.25,
                 JUnitProblem{"regressed: median 900 -> 640 cm (-28.9%), p = 0.0004", "regression",
                              "details\nline two"},
                 {},
                 {},
                 ""};
  JUnitCase error{"nightly.yaml",
                  "closed-loop",
                  0.0,
                  {},
                  JUnitProblem{"did not run: policy dir missing", "error", ""},
                  {},
                  ""};
  JUnitCase skipped{"nightly.yaml", "advised", 3.0, {}, {}, std::string("no baseline"), ""};
  s.cases = {pass, fail, error, skipped};
  return s;
}

TEST(JUnitXml, CountsAndAttributesAsJenkinsAndGitLabReadThem) {
  const auto root = testing::parse_xml(junit_xml(suite_with_every_kind()));
  EXPECT_EQ(root.name, "testsuite");
  EXPECT_EQ(root.attributes.at("name"), "nightly.yaml");
  EXPECT_EQ(root.attributes.at("tests"), "4");
  EXPECT_EQ(root.attributes.at("failures"), "1");
  EXPECT_EQ(root.attributes.at("errors"), "1");
  EXPECT_EQ(root.attributes.at("skipped"), "1");
  EXPECT_DOUBLE_EQ(std::stod(root.attributes.at("time")), 22.75);  // the cases' sum
  EXPECT_EQ(root.attributes.at("timestamp"), "2024-05-01T02:00:00");
  const auto cases = root.all("testcase");
  ASSERT_EQ(cases.size(), 4u);
  EXPECT_EQ(cases[1]->attributes.at("classname"), "nightly.yaml");
  EXPECT_EQ(cases[1]->attributes.at("name"), "sine-open-loop");
  EXPECT_DOUBLE_EQ(std::stod(cases[1]->attributes.at("time")), 7.25);
  const auto* failure = cases[1]->child("failure");
  ASSERT_NE(failure, nullptr);
  EXPECT_EQ(failure->attributes.at("message"),
            "regressed: median 900 -> 640 cm (-28.9%), p = 0.0004");
  EXPECT_EQ(failure->attributes.at("type"), "regression");
  EXPECT_EQ(failure->text, "details\nline two");
  EXPECT_EQ(cases[0]->child("failure"), nullptr);
  EXPECT_NE(cases[0]->child("system-out"), nullptr);
  EXPECT_NE(cases[2]->child("error"), nullptr);
  ASSERT_NE(cases[3]->child("skipped"), nullptr);
  EXPECT_EQ(cases[3]->child("skipped")->attributes.at("message"), "no baseline");
}

TEST(JUnitXml, MarkupQuotesControlCharactersAndBadUtf8StayWellFormed) {
  JUnitSuite s;
  s.name = "a<b>&\"c\"'d'";
  const std::string nasty = std::string("x < y && \"q\" 'a' ]]> \x01\x1f tab\there\nnew ") +
                            "\xff\xfe bad, caf\xc3\xa9 ok, \xe2\x82 cut";
  s.cases.push_back({"cls&", nasty, 1.0, JUnitProblem{nasty, "t\"", nasty}, {}, {}, nasty});
  const std::string doc = junit_xml(s);
  testing::XmlElement root;
  ASSERT_NO_THROW(root = testing::parse_xml(doc)) << doc;
  EXPECT_EQ(root.attributes.at("name"), "a<b>&\"c\"'d'");
  const auto* c = root.child("testcase");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->attributes.at("classname"), "cls&");
  // Attribute line breaks and tabs survive as references; forbidden bytes became '?'.
  const std::string expected =
      "x < y && \"q\" 'a' ]]> ?? tab\there\nnew ?? bad, caf\xc3\xa9 ok, ?? cut";
  EXPECT_EQ(c->attributes.at("name"), expected);
  EXPECT_EQ(c->child("failure")->attributes.at("message"), expected);
  EXPECT_EQ(c->child("failure")->text, expected);
  EXPECT_EQ(c->child("system-out")->text, expected);
}

TEST(JUnitXml, AnEmptySuiteIsStillAReport) {
  JUnitSuite s;
  s.name = "empty";
  const auto root = testing::parse_xml(junit_xml(s));
  EXPECT_EQ(root.attributes.at("tests"), "0");
  EXPECT_EQ(root.attributes.at("failures"), "0");
  EXPECT_EQ(root.attributes.at("time"), "0.000");
  EXPECT_TRUE(root.children.empty());
}

TEST(JUnitXml, WrittenAtomicallyAndReadableByXmllint) {
  const fs::path dir = testing::temp_dir("junit-write");
  const fs::path file = dir / "report.xml";
  write_junit(file, suite_with_every_kind());
  EXPECT_EQ(testing::read_file(file), junit_xml(suite_with_every_kind()));
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename(), "report.xml") << "a temporary file was left behind";
  }
  if (std::system("command -v xmllint >/dev/null 2>&1") != 0) GTEST_SKIP() << "no xmllint";
  EXPECT_EQ(std::system(("xmllint --noout '" + file.string() + "'").c_str()), 0);
}

}  // namespace
}  // namespace gaitcoach
