#pragma once

#include <memory>
#include <string>
#include <vector>

#include "teacher_bot/hand_events.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {

// A real Wiimote with a Nunchuk plugged in, paired over Bluetooth and driven by the kernel's
// hid-wiimote driver. The Wiimote's buttons and accelerometer come through libxwiimote; the
// Nunchuk's through its own input device node, read directly: Debian's libxwiimote (version 2)
// opens no Nunchuk events. Times are seconds since the source was opened, from the kernel's
// event stamps; accelerations are the driver's counts over a nominal count per g (uncalibrated:
// only their direction is used).
class WiimoteHandSource : public HandSource {
 public:
  // `device` is the Wiimote's HID device (/sys/bus/hid/devices/...), or empty for the first one
  // xwii_monitor finds. Throws InputError in one sentence naming what was looked for: no HID
  // device bound to the hid-wiimote driver, a path that is not one, a Wiimote without a Nunchuk,
  // an interface that cannot be opened (permissions).
  explicit WiimoteHandSource(const std::string& device = "");
  ~WiimoteHandSource() override;
  WiimoteHandSource(const WiimoteHandSource&) = delete;
  WiimoteHandSource& operator=(const WiimoteHandSource&) = delete;

  // Everything received since the last poll, without waiting; now_s is not needed.
  std::vector<HandEvent> poll(double now_s) override;
  // Blocks up to timeout_s for events (record-hands' loop), then returns what came.
  std::vector<HandEvent> wait(double timeout_s);
  bool finished() const override;
  std::string kind() const override { return "wiimote"; }
  std::string describe() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The HID devices bound to hid-wiimote that xwii_monitor lists (empty when there are none).
std::vector<std::string> list_wiimotes();

}  // namespace gaitcoach::teacher
