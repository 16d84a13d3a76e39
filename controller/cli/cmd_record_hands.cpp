#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "controller/cli/command.hpp"
#include "controller/cli/uses.hpp"
#include "controller/runtime/safety.hpp"
#include "robot/error.hpp"
#include "teacher_bot/handle_tilt.hpp"
#include "teacher_bot/person_teacher.hpp"
#include "teacher_bot/wiimote_device.hpp"

namespace gaitcoach::cli {
namespace {

// The stream goes line by line into a temporary file beside FILE, flushed as it comes, and is
// renamed to FILE at the end: FILE is either absent or a whole recording. Destroyed before
// finish(), the temporary file is removed.
class StreamFile {
 public:
  explicit StreamFile(const std::filesystem::path& path)
      : path_(path),
        tmp_(path.parent_path() /
             ("." + path.filename().string() + ".partial-" + std::to_string(::getpid()))) {
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw InputError("record-hands: cannot write " + tmp_.string() + " beside --out");
  }
  ~StreamFile() {
    if (!done_) {
      out_.close();
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  void line(const std::string& text) { out_ << text << '\n'; }
  void flush() {
    out_.flush();
    if (!out_) throw InputError("record-hands: writing " + tmp_.string() + " failed");
  }
  void finish() {
    flush();
    out_.close();
    std::filesystem::rename(tmp_, path_);
    done_ = true;
  }

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::ofstream out_;
  bool done_ = false;
};

std::string tilt_text(const std::optional<HandleTilt>& t) {
  char text[64];
  if (!t) return "roll      -  pitch      -";
  std::snprintf(text, sizeof text, "roll %+6.2f  pitch %+6.2f", t->roll_rad, t->pitch_rad);
  return text;
}

int run_record_hands(const Args& args) {
  const std::filesystem::path out = args.str("out");
  if (out.empty()) throw InputError("--out is required: the hand-event file to write");
  const std::filesystem::path parent = out.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw InputError("--out " + out.string() + ": folder " + parent.string() + " does not exist");
  }
  const double seconds = args.number("seconds");
  if (!(seconds >= 0)) throw InputError("--seconds must be >= 0 (0: until Home or Ctrl-C)");

  WiimoteHandSource hands(args.maybe("device").value_or(""));
  StreamFile file(out);
  file.line(std::string(kHandEventsHeader));
  file.line("# recorded by gaitcoach record-hands from " + hands.describe());
  file.line("# time_s handle ax_g ay_g az_g buttons");
  clear_stop_signal();
  install_stop_signal_handlers();
  std::cerr << "record-hands: recording " << hands.describe() << "; press Home (or Ctrl-C) to stop"
            << std::endl;

  const bool tty = isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  auto last_line = start;
  long events = 0;
  std::uint32_t wiimote_buttons = 0;
  // The tilts from lying flat on the back, for checking the axes (docs/teacher.md).
  const Eigen::Vector3d flat(0, 0, 1);
  std::optional<HandleTilt> wiimote_tilt, nunchuk_tilt;
  std::string why = "Ctrl-C";
  while (true) {
    if (stop_signal_received()) break;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (seconds > 0 && elapsed >= seconds) {
      why = "the seconds elapsed";
      break;
    }
    bool home = false;
    for (const HandEvent& e : hands.wait(0.05)) {
      file.line(format_hand_event(e));
      ++events;
      const Eigen::Vector3d a(e.accel_g[0], e.accel_g[1], e.accel_g[2]);
      if (e.handle == Handle::kWiimote) {
        home = home || ((e.buttons & ~wiimote_buttons) & person_button::kEndSession);
        wiimote_buttons = e.buttons;
        wiimote_tilt = tilt_from_neutral(flat, a);
      } else {
        nunchuk_tilt = tilt_from_neutral(flat, a);
      }
    }
    file.flush();
    if (home) {
      why = "Home pressed";
      break;
    }
    if (hands.finished()) {
      why = "the Wiimote went away";
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (tty && now - last_line > std::chrono::milliseconds(100)) {
      last_line = now;
      std::cerr << "\rrecord-hands: " << static_cast<int>(elapsed) << " s, " << events
                << " events; wiimote " << tilt_text(wiimote_tilt) << "; nunchuk "
                << tilt_text(nunchuk_tilt) << "; " << buttons_text(wiimote_buttons) << "   "
                << std::flush;
    }
  }
  file.finish();
  if (tty) std::cerr << "\n";
  std::cout << "record-hands: stopped (" << why << "): " << events << " events; wrote "
            << out.string() << "\n";
  return 0;
}

}  // namespace

Command record_hands_command() {
  Command c;
  c.name = "record-hands";
  c.summary = "record a person's Wiimote and Nunchuk as a hand-event stream, for replaying";
  c.usage = "--out FILE [--device PATH] [--seconds S]";
  c.description =
      "Reads a connected Wiimote with a Nunchuk (the hid-wiimote driver, libxwiimote) and writes\n"
      "every reading of each handle's accelerometer and buttons to FILE in gaitcoach's\n"
      "hand-event format (docs/teacher.md), until Home is pressed, Ctrl-C, --seconds, or the\n"
      "Wiimote goes away. The lines go to a temporary file beside FILE that is renamed to FILE\n"
      "at the end. `gaitcoach demonstrate --teacher replay:FILE` plays the stream back against\n"
      "any cycle, as the person's hands. The line on stderr shows each handle's roll and pitch\n"
      "from lying flat, for checking the axes.";
  c.flags = {{"out", "FILE", "the hand-event file to write", ""},
             {"device", "PATH",
              "the Wiimote's HID device (/sys/bus/hid/devices/...); default the first found", ""},
             {"seconds", "S", "stop after this long; 0 records until Home or Ctrl-C", "0"}};
  c.run = run_record_hands;
  return c;
}

}  // namespace gaitcoach::cli
