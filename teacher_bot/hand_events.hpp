#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {

// The two handles of the papers' interface: the Wiimote in the right hand, the Nunchuk in the
// left.
enum class Handle : std::uint8_t { kWiimote, kNunchuk };
std::string_view to_string(Handle handle);  // "wiimote", "nunchuk"

// A handle's buttons, one bit each. The Wiimote has A, B, 1, 2, +, -, Home and the cross; the
// Nunchuk C and Z.
namespace hand_button {
inline constexpr std::uint32_t kA = 1u << 0;
inline constexpr std::uint32_t kB = 1u << 1;
inline constexpr std::uint32_t kOne = 1u << 2;
inline constexpr std::uint32_t kTwo = 1u << 3;
inline constexpr std::uint32_t kPlus = 1u << 4;
inline constexpr std::uint32_t kMinus = 1u << 5;
inline constexpr std::uint32_t kHome = 1u << 6;
inline constexpr std::uint32_t kUp = 1u << 7;
inline constexpr std::uint32_t kDown = 1u << 8;
inline constexpr std::uint32_t kLeft = 1u << 9;
inline constexpr std::uint32_t kRight = 1u << 10;
inline constexpr std::uint32_t kC = 1u << 11;
inline constexpr std::uint32_t kZ = 1u << 12;
}  // namespace hand_button

// One reading of one handle: its accelerometer and the buttons held on it.
struct HandEvent {
  double time_s = 0.0;  // since the stream began
  Handle handle = Handle::kWiimote;
  // In the handle's own frame, in g: x toward its right side, y toward its front end (the
  // Wiimote's IR window, the Nunchuk's C and Z buttons), z out of its face (the Wiimote's
  // buttons, the Nunchuk's stick). A handle lying still on its back on a table reads (0, 0, 1).
  std::array<double, 3> accel_g{};
  std::uint32_t buttons = 0;  // hand_button bits held on this handle
};

// The hand-event text format, version 1 (docs/teacher.md):
//   gaitcoach-hands 1                       the first line
//   # any comment                           '#' to the end of a line; blank lines are skipped
//   time_s handle ax_g ay_g az_g buttons    one event a line, whitespace between fields
// handle is "wiimote" or "nunchuk"; buttons "-" for none, else the names held joined by '+'
// (A B 1 2 plus minus home up down left right C Z). Times are seconds from the stream's start,
// never decreasing.
inline constexpr std::string_view kHandEventsHeader = "gaitcoach-hands 1";
std::string buttons_text(std::uint32_t buttons);
// One line of the format, without its newline; numbers written so that they read back exactly.
std::string format_hand_event(const HandEvent& event);
// Throws InputError "NAME:LINE: ..." naming the field and what was expected, for a missing or
// other header, a line with other than six fields, an unknown handle or button, a number that
// does not parse or is not finite, a negative time or one before the line above.
std::vector<HandEvent> parse_hand_events(std::string_view text, const std::string& name);
// The same for a file; InputError when it cannot be read.
std::vector<HandEvent> read_hand_events(const std::filesystem::path& path);

// Where a person's hand events come from: a real controller, or a recorded stream played back.
// The person teacher reads both the same way.
class HandSource {
 public:
  virtual ~HandSource() = default;
  // The events that have happened by now_s on the session's clock, in time order, each once. A
  // device returns what it has received (its clock is the wall clock the session is paced to);
  // a replay returns the events stamped up to now_s.
  virtual std::vector<HandEvent> poll(double now_s) = 0;
  // True once no event will come again: a replay played to its end, a controller gone.
  virtual bool finished() const = 0;
  // "wiimote" or "replay", for the demonstration's log.
  virtual std::string kind() const = 0;
  // The device's sysfs path, or the replayed file.
  virtual std::string describe() const = 0;
};

// A recorded stream played back against the session's clock.
class ReplayHandSource : public HandSource {
 public:
  ReplayHandSource(std::vector<HandEvent> events, std::string name);
  // read_hand_events(path), named by the path.
  explicit ReplayHandSource(const std::filesystem::path& path);

  std::vector<HandEvent> poll(double now_s) override;
  bool finished() const override { return next_ >= events_.size(); }
  std::string kind() const override { return "replay"; }
  std::string describe() const override { return name_; }

 private:
  std::vector<HandEvent> events_;
  std::string name_;
  std::size_t next_ = 0;
};

}  // namespace gaitcoach::teacher
