#include "teacher_bot/wiimote_device.hpp"

#include <fcntl.h>
#include <linux/input.h>
#include <poll.h>
#include <sys/time.h>
#include <unistd.h>
#include <xwiimote.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "robot/error.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {
namespace {

// Nominal counts per g of the driver's 10-bit readings (0 g at 0x200, subtracted by the driver):
// about 100 on the Wiimote's accelerometer and 200 on the Nunchuk's.
constexpr double kWiimoteCountsPerG = 100.0;
constexpr double kNunchukCountsPerG = 200.0;
constexpr const char* kNunchukInputName = "Nintendo Wii Remote Nunchuk";

std::string trimmed_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string text;
  std::getline(in, text);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// The Nunchuk's event node under the Wiimote's HID device: the input device of that name.
std::string nunchuk_node(const std::string& syspath) {
  std::error_code ec;
  const std::filesystem::path input = std::filesystem::path(syspath) / "input";
  for (const auto& dev : std::filesystem::directory_iterator(input, ec)) {
    if (trimmed_file(dev.path() / "name") != kNunchukInputName) continue;
    for (const auto& sub : std::filesystem::directory_iterator(dev.path(), ec)) {
      const std::string name = sub.path().filename().string();
      if (name.rfind("event", 0) == 0) return "/dev/input/" + name;
    }
  }
  return "";
}

std::uint32_t wiimote_bit(unsigned int code) {
  switch (code) {
    case XWII_KEY_A:
      return hand_button::kA;
    case XWII_KEY_B:
      return hand_button::kB;
    case XWII_KEY_ONE:
      return hand_button::kOne;
    case XWII_KEY_TWO:
      return hand_button::kTwo;
    case XWII_KEY_PLUS:
      return hand_button::kPlus;
    case XWII_KEY_MINUS:
      return hand_button::kMinus;
    case XWII_KEY_HOME:
      return hand_button::kHome;
    case XWII_KEY_UP:
      return hand_button::kUp;
    case XWII_KEY_DOWN:
      return hand_button::kDown;
    case XWII_KEY_LEFT:
      return hand_button::kLeft;
    case XWII_KEY_RIGHT:
      return hand_button::kRight;
    default:
      return 0;
  }
}

double seconds(const timeval& t) {
  return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
}

}  // namespace

std::vector<std::string> list_wiimotes() {
  std::vector<std::string> found;
  xwii_monitor* monitor = xwii_monitor_new(false, false);
  if (monitor == nullptr) return found;
  while (char* path = xwii_monitor_poll(monitor)) {
    found.emplace_back(path);
    std::free(path);
  }
  xwii_monitor_unref(monitor);
  return found;
}

struct WiimoteHandSource::Impl {
  std::string syspath;
  xwii_iface* iface = nullptr;
  int nunchuk_fd = -1;
  double origin_s = 0.0;
  double wiimote_last_s = 0.0;  // each stream's stamps kept in order
  double nunchuk_last_s = 0.0;
  bool gone = false;
  std::array<double, 3> wiimote_accel{0, 0, 1};
  std::uint32_t wiimote_buttons = 0;
  std::array<double, 3> nunchuk_accel{0, 0, 1};
  std::uint32_t nunchuk_buttons = 0;

  ~Impl() {
    if (nunchuk_fd >= 0) ::close(nunchuk_fd);
    if (iface != nullptr) xwii_iface_unref(iface);
  }

  // Kernel stamps are of the wall clock; kept in order and from the source's opening on.
  double stamp(const timeval& t, double& last_s) {
    last_s = std::max(last_s, seconds(t) - origin_s);
    return last_s;
  }

  void read_wiimote(std::vector<HandEvent>& out) {
    while (!gone) {
      xwii_event ev{};
      const int r = xwii_iface_dispatch(iface, &ev, sizeof ev);
      if (r == -EAGAIN) return;
      if (r < 0) {
        gone = true;
        return;
      }
      HandEvent e;
      e.handle = Handle::kWiimote;
      if (ev.type == XWII_EVENT_KEY) {
        const std::uint32_t bit = wiimote_bit(ev.v.key.code);
        if (bit == 0) continue;
        if (ev.v.key.state == 0) {
          wiimote_buttons &= ~bit;
        } else {
          wiimote_buttons |= bit;
        }
      } else if (ev.type == XWII_EVENT_ACCEL) {
        wiimote_accel = {ev.v.abs[0].x / kWiimoteCountsPerG, ev.v.abs[0].y / kWiimoteCountsPerG,
                         ev.v.abs[0].z / kWiimoteCountsPerG};
      } else if (ev.type == XWII_EVENT_WATCH) {
        if (!(xwii_iface_opened(iface) & XWII_IFACE_CORE)) gone = true;
        continue;
      } else {
        continue;
      }
      e.time_s = stamp(ev.time, wiimote_last_s);
      e.accel_g = wiimote_accel;
      e.buttons = wiimote_buttons;
      out.push_back(e);
    }
  }

  void read_nunchuk(std::vector<HandEvent>& out) {
    while (!gone) {
      input_event in{};
      const ssize_t n = ::read(nunchuk_fd, &in, sizeof in);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
      if (n != static_cast<ssize_t>(sizeof in)) {
        gone = true;  // unplugged, or the Wiimote went away
        return;
      }
      if (in.type == EV_ABS) {
        if (in.code == ABS_RX) nunchuk_accel[0] = in.value / kNunchukCountsPerG;
        if (in.code == ABS_RY) nunchuk_accel[1] = in.value / kNunchukCountsPerG;
        if (in.code == ABS_RZ) nunchuk_accel[2] = in.value / kNunchukCountsPerG;
      } else if (in.type == EV_KEY && (in.code == BTN_C || in.code == BTN_Z)) {
        const std::uint32_t bit = in.code == BTN_C ? hand_button::kC : hand_button::kZ;
        if (in.value == 0) {
          nunchuk_buttons &= ~bit;
        } else {
          nunchuk_buttons |= bit;
        }
      } else if (in.type == EV_SYN && in.code == SYN_REPORT) {
        HandEvent e;
        e.handle = Handle::kNunchuk;
        e.time_s = stamp(in.time, nunchuk_last_s);
        e.accel_g = nunchuk_accel;
        e.buttons = nunchuk_buttons;
        out.push_back(e);
      }
    }
  }
};

WiimoteHandSource::WiimoteHandSource(const std::string& device) : impl_(std::make_unique<Impl>()) {
  std::string syspath = device;
  if (syspath.empty()) {
    const auto found = list_wiimotes();
    if (found.empty()) {
      throw InputError(
          "wiimote: no Wiimote found: xwii_monitor lists no HID device bound to the hid-wiimote "
          "driver under /sys/bus/hid/devices (pair and connect the Wiimote with bluetoothctl, "
          "and load the driver: modprobe hid-wiimote)");
    }
    syspath = found.front();
  }
  impl_->syspath = syspath;
  const int r = xwii_iface_new(&impl_->iface, syspath.c_str());
  if (r < 0) {
    impl_->iface = nullptr;
    throw InputError("wiimote: " + syspath +
                     " is not a Wiimote: no HID device bound to the hid-wiimote driver there (" +
                     std::strerror(-r) + ")");
  }
  const int opened = xwii_iface_open(impl_->iface, XWII_IFACE_CORE | XWII_IFACE_ACCEL);
  if (opened < 0) {
    throw InputError("wiimote: cannot open the Wiimote's buttons and accelerometer at " + syspath +
                     " (" + std::strerror(-opened) +
                     "; the /dev/input nodes may need read access)");
  }
  const std::string node = nunchuk_node(syspath);
  if (node.empty()) {
    char* extension = nullptr;
    std::string plugged = "unknown";
    if (xwii_iface_get_extension(impl_->iface, &extension) == 0 && extension != nullptr) {
      plugged = extension;
      std::free(extension);
    }
    throw InputError("wiimote: no Nunchuk plugged into the Wiimote at " + syspath +
                     " (no input device '" + kNunchukInputName + "'; extension: " + plugged + ")");
  }
  impl_->nunchuk_fd = ::open(node.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (impl_->nunchuk_fd < 0) {
    throw InputError("wiimote: cannot open the Nunchuk's " + node + " (" + std::strerror(errno) +
                     ")");
  }
  timeval now{};
  gettimeofday(&now, nullptr);
  impl_->origin_s = seconds(now);
}

WiimoteHandSource::~WiimoteHandSource() = default;

std::vector<HandEvent> WiimoteHandSource::poll(double) {
  std::vector<HandEvent> out;
  impl_->read_wiimote(out);
  impl_->read_nunchuk(out);
  std::stable_sort(out.begin(), out.end(),
                   [](const HandEvent& a, const HandEvent& b) { return a.time_s < b.time_s; });
  return out;
}

std::vector<HandEvent> WiimoteHandSource::wait(double timeout_s) {
  if (!impl_->gone) {
    pollfd fds[2] = {{xwii_iface_get_fd(impl_->iface), POLLIN, 0}, {impl_->nunchuk_fd, POLLIN, 0}};
    ::poll(fds, 2, static_cast<int>(std::max(0.0, timeout_s) * 1000.0));
  }
  return poll(0.0);
}

bool WiimoteHandSource::finished() const {
  return impl_->gone;
}

std::string WiimoteHandSource::describe() const {
  return impl_->syspath;
}

}  // namespace gaitcoach::teacher
