#include "teacher_bot/hand_events.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "robot/error.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {
namespace {

struct ButtonName {
  std::uint32_t bit;
  std::string_view name;
};

constexpr ButtonName kButtonNames[] = {
    {hand_button::kA, "A"},       {hand_button::kB, "B"},         {hand_button::kOne, "1"},
    {hand_button::kTwo, "2"},     {hand_button::kPlus, "plus"},   {hand_button::kMinus, "minus"},
    {hand_button::kHome, "home"}, {hand_button::kUp, "up"},       {hand_button::kDown, "down"},
    {hand_button::kLeft, "left"}, {hand_button::kRight, "right"}, {hand_button::kC, "C"},
    {hand_button::kZ, "Z"},
};

std::string number_text(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

}  // namespace

std::string_view to_string(Handle handle) {
  return handle == Handle::kWiimote ? "wiimote" : "nunchuk";
}

std::string buttons_text(std::uint32_t buttons) {
  std::string text;
  for (const ButtonName& b : kButtonNames) {
    if (buttons & b.bit) {
      if (!text.empty()) text += '+';
      text += b.name;
    }
  }
  return text.empty() ? "-" : text;
}

std::string format_hand_event(const HandEvent& e) {
  std::string line = number_text(e.time_s);
  line += ' ';
  line += to_string(e.handle);
  for (double a : e.accel_g) line += ' ' + number_text(a);
  line += ' ' + buttons_text(e.buttons);
  return line;
}

std::vector<HandEvent> parse_hand_events(std::string_view text, const std::string& name) {
  std::vector<HandEvent> events;
  bool header_seen = false;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto where = [&] { return name + ":" + std::to_string(line_number) + ": "; };
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    const auto fields = fields_of(line);
    if (fields.empty()) continue;
    if (!header_seen) {
      if (fields.size() != 2 || fields[0] != "gaitcoach-hands") {
        throw InputError(where() + "expected the header line '" + std::string(kHandEventsHeader) +
                         "', got '" + std::string(line) + "'");
      }
      if (fields[1] != "1") {
        throw InputError(where() + "hand-event format version " + std::string(fields[1]) +
                         " is not known (this build reads version 1)");
      }
      header_seen = true;
      continue;
    }
    if (fields.size() != 6) {
      throw InputError(where() + "expected 6 fields (time_s handle ax_g ay_g az_g buttons), got " +
                       std::to_string(fields.size()));
    }
    const auto number = [&](std::string_view field, const char* what) {
      double v = 0.0;
      const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
      if (r.ec != std::errc() || r.ptr != field.data() + field.size() || !std::isfinite(v)) {
        throw InputError(where() + "field " + what + ": expected a finite number, got '" +
                         std::string(field) + "'");
      }
      return v;
    };
    HandEvent e;
    e.time_s = number(fields[0], "time_s");
    if (e.time_s < 0) {
      throw InputError(where() + "field time_s: expected a time >= 0, got " +
                       number_text(e.time_s));
    }
    if (!events.empty() && e.time_s < events.back().time_s) {
      throw InputError(where() + "field time_s: " + number_text(e.time_s) +
                       " s comes before the line above's " + number_text(events.back().time_s) +
                       " s (times must not decrease)");
    }
    if (fields[1] == "wiimote") {
      e.handle = Handle::kWiimote;
    } else if (fields[1] == "nunchuk") {
      e.handle = Handle::kNunchuk;
    } else {
      throw InputError(where() + "field handle: expected wiimote or nunchuk, got '" +
                       std::string(fields[1]) + "'");
    }
    e.accel_g = {number(fields[2], "ax_g"), number(fields[3], "ay_g"), number(fields[4], "az_g")};
    if (fields[5] != "-") {
      std::string_view rest = fields[5];
      while (true) {
        const std::size_t plus = rest.find('+');
        const std::string_view button = rest.substr(0, plus);
        bool known = false;
        for (const ButtonName& b : kButtonNames) {
          if (b.name == button) {
            e.buttons |= b.bit;
            known = true;
          }
        }
        if (!known) {
          throw InputError(where() + "field buttons: unknown button '" + std::string(button) +
                           "' (expected - or names from A B 1 2 plus minus home up down left " +
                           "right C Z joined by +)");
        }
        if (plus == std::string_view::npos) break;
        rest = rest.substr(plus + 1);
      }
    }
    events.push_back(e);
  }
  if (!header_seen) {
    throw InputError(name + ": empty; expected the header line '" + std::string(kHandEventsHeader) +
                     "'");
  }
  return events;
}

std::vector<HandEvent> read_hand_events(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot read the hand-event file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_hand_events(text.str(), path.string());
}

ReplayHandSource::ReplayHandSource(std::vector<HandEvent> events, std::string name)
    : events_(std::move(events)), name_(std::move(name)) {}

ReplayHandSource::ReplayHandSource(const std::filesystem::path& path)
    : ReplayHandSource(read_hand_events(path), path.string()) {}

std::vector<HandEvent> ReplayHandSource::poll(double now_s) {
  std::vector<HandEvent> due;
  while (next_ < events_.size() && events_[next_].time_s <= now_s) due.push_back(events_[next_++]);
  return due;
}

}  // namespace gaitcoach::teacher
