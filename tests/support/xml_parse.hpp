#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/uses.hpp"

namespace gaitcoach::testing {

// A strict reader for the XML that reports write (declaration, elements, attributes, character
// data, the five named entities and numeric character references; no DTD, comments, CDATA or
// processing instructions besides the declaration). It throws std::runtime_error with the byte
// offset on anything a conforming parser would reject in that subset, so a test can tell a
// well-formed document from a merely plausible one.
struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::vector<XmlElement> children;
  std::string text;  // character data directly inside, references resolved

  const XmlElement* child(const std::string& n) const {
    for (const auto& c : children) {
      if (c.name == n) return &c;
    }
    return nullptr;
  }
  std::vector<const XmlElement*> all(const std::string& n) const {
    std::vector<const XmlElement*> out;
    for (const auto& c : children) {
      if (c.name == n) out.push_back(&c);
    }
    return out;
  }
};

class XmlReader {
 public:
  explicit XmlReader(const std::string& doc) : s_(doc) {}

  XmlElement document() {
    check_utf8();
    if (s_.compare(0, 5, "<?xml") == 0) {
      const auto end = s_.find("?>");
      if (end == std::string::npos) fail("unterminated XML declaration");
      i_ = end + 2;
    }
    space();
    XmlElement root = element();
    space();
    if (i_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("XML: " + what + " at byte " + std::to_string(i_));
  }
  bool at_end() const { return i_ >= s_.size(); }
  char peek() const { return at_end() ? '\0' : s_[i_]; }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  void space() {
    while (!at_end() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) {
      ++i_;
    }
  }
  static bool name_start(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':';
  }
  static bool name_char(char c) {
    return name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
  }
  std::string name() {
    if (!name_start(peek())) fail("expected a name");
    const std::size_t start = i_;
    while (name_char(peek())) ++i_;
    return s_.substr(start, i_ - start);
  }
  static void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }
  void reference(std::string& out) {
    expect('&');
    const auto end = s_.find(';', i_);
    if (end == std::string::npos || end - i_ > 10) fail("unterminated entity reference");
    const std::string ref = s_.substr(i_, end - i_);
    i_ = end + 1;
    static const std::map<std::string, char> named{
        {"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
    if (const auto it = named.find(ref); it != named.end()) {
      out += it->second;
      return;
    }
    if (ref.size() < 2 || ref[0] != '#') fail("unknown entity '&" + ref + ";'");
    const bool hex = ref[1] == 'x';
    const std::string digits = ref.substr(hex ? 2 : 1);
    if (digits.empty() || digits.find_first_not_of(hex ? "0123456789abcdefABCDEF" : "0123456789") !=
                              std::string::npos) {
      fail("malformed character reference '&" + ref + ";'");
    }
    const unsigned long cp = std::stoul(digits, nullptr, hex ? 16 : 10);
    const bool allowed = cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0xD7FF) ||
                         (cp >= 0xE000 && cp <= 0xFFFD) || (cp >= 0x10000 && cp <= 0x10FFFF);
    if (!allowed) fail("character reference to a character XML forbids");
    append_utf8(out, static_cast<std::uint32_t>(cp));
  }
  XmlElement element() {
    expect('<');
    XmlElement e;
    e.name = name();
    for (;;) {
      const std::size_t before = i_;
      space();
      if (peek() == '/') {
        ++i_;
        expect('>');
        return e;
      }
      if (peek() == '>') {
        ++i_;
        break;
      }
      if (i_ == before) fail("expected white space before an attribute");
      const std::string key = name();
      space();
      expect('=');
      space();
      const char quote = peek();
      if (quote != '"' && quote != '\'') fail("attribute value not quoted");
      ++i_;
      std::string value;
      while (peek() != quote) {
        if (at_end()) fail("unterminated attribute value");
        if (peek() == '<') fail("'<' in an attribute value");
        if (peek() == '&') {
          reference(value);
        } else {
          const char c = s_[i_++];
          value += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
        }
      }
      ++i_;
      if (!e.attributes.emplace(key, value).second) fail("attribute '" + key + "' repeated");
    }
    for (;;) {
      if (at_end()) fail("element <" + e.name + "> not closed");
      if (peek() == '<') {
        if (s_.compare(i_, 2, "</") == 0) {
          i_ += 2;
          const std::string closing = name();
          if (closing != e.name) fail("</" + closing + "> closes <" + e.name + ">");
          space();
          expect('>');
          return e;
        }
        if (s_.compare(i_, 2, "<!") == 0 || s_.compare(i_, 2, "<?") == 0) {
          fail("comments, CDATA and processing instructions are outside this reader's subset");
        }
        e.children.push_back(element());
      } else if (peek() == '&') {
        reference(e.text);
      } else {
        if (peek() == '>' && i_ >= 2 && s_.compare(i_ - 2, 3, "]]>") == 0) fail("']]>' in text");
        e.text += s_[i_++];
      }
    }
  }
  void check_utf8() {
    for (std::size_t k = 0; k < s_.size();) {
      const auto c = static_cast<unsigned char>(s_[k]);
      std::size_t n = c < 0x80             ? 1
                      : (c & 0xE0) == 0xC0 ? 2
                      : (c & 0xF0) == 0xE0 ? 3
                      : (c & 0xF8) == 0xF0 ? 4
                                           : 0;
      if (n == 0 || k + n > s_.size()) {
        i_ = k;
        fail("invalid UTF-8");
      }
      if (n == 1 && c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
        i_ = k;
        fail("control character");
      }
      for (std::size_t m = 1; m < n; ++m) {
        if ((static_cast<unsigned char>(s_[k + m]) & 0xC0) != 0x80) {
          i_ = k;
          fail("invalid UTF-8");
        }
      }
      k += n;
    }
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

inline XmlElement parse_xml(const std::string& doc) {
  return XmlReader(doc).document();
}

}  // namespace gaitcoach::testing
