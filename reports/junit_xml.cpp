#include "reports/junit_xml.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "reports/uses.hpp"
#include "robot/io/atomic_write.hpp"

namespace gaitcoach::reports {
namespace {

// Length of the valid UTF-8 sequence starting at s[i] that XML 1.0 allows, or 0.
std::size_t xml_char_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return (c >= 0x20 || c == '\t' || c == '\n' || c == '\r') ? 1 : 0;
  std::size_t n = 0;
  std::uint32_t cp = 0;
  if ((c & 0xE0) == 0xC0) {
    n = 2;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  static constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n]) return 0;  // overlong
  if ((cp >= 0xD800 && cp <= 0xDFFF) || cp == 0xFFFE || cp == 0xFFFF || cp > 0x10FFFF) return 0;
  return n;
}

std::string escape(std::string_view text, bool in_attribute) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = xml_char_length(text, i);
    if (n == 0) {
      out += '?';
      ++i;
      continue;
    }
    if (n == 1) {
      switch (text[i]) {
        case '&':
          out += "&amp;";
          break;
        case '<':
          out += "&lt;";
          break;
        case '>':
          out += "&gt;";
          break;
        case '"':
          out += "&quot;";
          break;
        case '\'':
          out += "&apos;";
          break;
        default:
          // Attribute values normalise raw line breaks and tabs to spaces; references keep them.
          if (in_attribute && (text[i] == '\n' || text[i] == '\r' || text[i] == '\t')) {
            out += "&#" + std::to_string(static_cast<int>(text[i])) + ";";
          } else {
            out += text[i];
          }
      }
    } else {
      out.append(text.substr(i, n));
    }
    i += n;
  }
  return out;
}

std::string seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", std::isfinite(s) && s > 0.0 ? s : 0.0);
  return buffer;
}

std::string attribute(const char* name, std::string_view value) {
  return std::string(" ") + name + "=\"" + xml_escape(value) + "\"";
}

void problem(std::string& out, const char* tag, const JUnitProblem& p) {
  out += std::string("    <") + tag + attribute("message", p.message);
  if (!p.type.empty()) out += attribute("type", p.type);
  if (p.text.empty()) {
    out += "/>\n";
  } else {
    out += ">" + escape(p.text, false) + "</" + tag + ">\n";
  }
}

}  // namespace

std::string xml_escape(std::string_view text) {
  return escape(text, true);
}

std::string junit_xml(const JUnitSuite& suite) {
  int failures = 0, errors = 0, skipped = 0;
  double total_s = 0.0;
  for (const auto& c : suite.cases) {
    failures += c.failure ? 1 : 0;
    errors += c.error ? 1 : 0;
    skipped += c.skipped ? 1 : 0;
    if (std::isfinite(c.time_s) && c.time_s > 0.0) total_s += c.time_s;
  }
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite";
  out += attribute("name", suite.name);
  out += attribute("tests", std::to_string(suite.cases.size()));
  out += attribute("failures", std::to_string(failures));
  out += attribute("errors", std::to_string(errors));
  out += attribute("skipped", std::to_string(skipped));
  out += attribute("time", seconds(suite.time_s.value_or(total_s)));
  if (!suite.timestamp.empty()) out += attribute("timestamp", suite.timestamp);
  out += ">\n";
  for (const auto& c : suite.cases) {
    out += "  <testcase" + attribute("classname", c.classname) + attribute("name", c.name) +
           attribute("time", seconds(c.time_s));
    if (!c.failure && !c.error && !c.skipped && c.system_out.empty()) {
      out += "/>\n";
      continue;
    }
    out += ">\n";
    if (c.failure) problem(out, "failure", *c.failure);
    if (c.error) problem(out, "error", *c.error);
    if (c.skipped) out += "    <skipped" + attribute("message", *c.skipped) + "/>\n";
    if (!c.system_out.empty()) {
      out += "    <system-out>" + escape(c.system_out, false) + "</system-out>\n";
    }
    out += "  </testcase>\n";
  }
  out += "</testsuite>\n";
  return out;
}

void write_junit(const std::filesystem::path& path, const JUnitSuite& suite) {
  write_file_atomic(path, junit_xml(suite));
}

}  // namespace gaitcoach::reports
