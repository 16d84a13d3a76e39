#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reports/uses.hpp"

namespace gaitcoach::reports {

// JUnit XML as the report views of Jenkins and GitLab read it: one <testsuite> with the usual
// counts, one <testcase> per check.

struct JUnitProblem {
  std::string message;  // one line, shown in the list of failures
  std::string type;     // e.g. "regression"
  std::string text;     // the details, shown when the case is opened
};

struct JUnitCase {
  std::string classname;
  std::string name;
  double time_s = 0.0;
  std::optional<JUnitProblem> failure;  // the check ran and found a problem
  std::optional<JUnitProblem> error;    // the check could not run
  std::optional<std::string> skipped;   // why it was not checked
  std::string system_out;               // empty: no <system-out>
};

struct JUnitSuite {
  std::string name;
  std::string timestamp;  // ISO-8601 without zone suffix as the schema has it; empty: omitted
  std::optional<double> time_s;  // unset: the sum of the cases' times
  std::vector<JUnitCase> cases;
};

// The document: an XML declaration and a <testsuite name tests failures errors skipped time
// [timestamp]> root. Text is escaped, and characters XML 1.0 cannot hold (control characters,
// invalid UTF-8) become '?', so the document is always well-formed.
std::string junit_xml(const JUnitSuite& suite);

// Writes junit_xml(suite) to a temporary file beside `path` and renames it into place.
void write_junit(const std::filesystem::path& path, const JUnitSuite& suite);

// Text as an XML attribute value or character data: markup characters and quotes escaped, line
// breaks and tabs as character references, the characters XML cannot hold as '?'.
std::string xml_escape(std::string_view text);

}  // namespace gaitcoach::reports
