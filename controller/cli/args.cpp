#include "controller/cli/args.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "controller/cli/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::cli {

Args::Args(std::string command, std::vector<FlagSpec> specs)
    : command_(std::move(command)), specs_(std::move(specs)) {}

const FlagSpec& Args::spec(const std::string& name) const {
  for (const auto& s : specs_) {
    if (s.name == name) return s;
  }
  throw std::logic_error("flag --" + name + " is not declared for " + command_);
}

void Args::parse(const std::vector<std::string>& argv) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (arg.rfind("--", 0) != 0 || arg == "--") {
      if (!arg.empty() && arg[0] == '-' && arg.size() > 1 && arg != "--") {
        throw InputError("gaitcoach " + command_ + ": unknown option '" + arg +
                         "' (see gaitcoach " + command_ + " --help)");
      }
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const FlagSpec* found = nullptr;
    for (const auto& s : specs_) {
      if (s.name == name) found = &s;
    }
    if (found == nullptr) {
      throw InputError("gaitcoach " + command_ + ": unknown flag '--" + name + "' (see gaitcoach " +
                       command_ + " --help)");
    }
    std::string value;
    if (found->value_name.empty()) {
      if (inline_value) {
        throw InputError("gaitcoach " + command_ + ": --" + name + " takes no value");
      }
      value = "1";
    } else if (inline_value) {
      value = *inline_value;
    } else {
      if (i + 1 >= argv.size()) {
        throw InputError("gaitcoach " + command_ + ": --" + name + " needs a value (" +
                         found->value_name + ")");
      }
      value = argv[++i];
    }
    auto& slot = values_[name];
    if (!slot.empty() && !found->repeatable) {
      throw InputError("gaitcoach " + command_ + ": --" + name + " given more than once");
    }
    slot.push_back(value);
  }
}

bool Args::declared(const std::string& name) const {
  for (const auto& s : specs_) {
    if (s.name == name) return true;
  }
  return false;
}

bool Args::has(const std::string& name) const {
  spec(name);
  return values_.count(name) > 0;
}

std::optional<std::string> Args::maybe(const std::string& name) const {
  const auto& s = spec(name);
  const auto it = values_.find(name);
  if (it != values_.end()) return it->second.back();
  if (!s.default_value.empty()) return s.default_value;
  return std::nullopt;
}

std::string Args::str(const std::string& name) const {
  const auto v = maybe(name);
  if (!v) throw InputError("gaitcoach " + command_ + ": --" + name + " is required");
  return *v;
}

std::vector<std::string> Args::all(const std::string& name) const {
  spec(name);
  const auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::vector<std::pair<std::string, std::vector<std::string>>> Args::settings() const {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& s : specs_) {
    const auto it = values_.find(s.name);
    if (it != values_.end()) {
      out.emplace_back(s.name, it->second);
    } else if (!s.default_value.empty() && !s.value_name.empty()) {
      out.emplace_back(s.name, std::vector<std::string>{s.default_value});
    } else {
      out.emplace_back(s.name, std::vector<std::string>{});
    }
  }
  return out;
}

std::vector<std::string> Args::given(const std::vector<std::string>& leave_out) const {
  std::vector<std::string> out;
  for (const auto& s : specs_) {
    const auto it = values_.find(s.name);
    if (it == values_.end()) continue;
    if (std::find(leave_out.begin(), leave_out.end(), s.name) != leave_out.end()) continue;
    for (const auto& v : it->second) {
      out.push_back(s.value_name.empty() ? "--" + s.name : "--" + s.name + "=" + v);
    }
  }
  out.insert(out.end(), positional_.begin(), positional_.end());
  return out;
}

double Args::number(const std::string& name) const {
  const std::string text = str(name);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(v)) {
    throw InputError("gaitcoach " + command_ + ": --" + name + " expects a number, got '" + text +
                     "'");
  }
  return v;
}

std::vector<std::pair<std::string, double>> Args::named_numbers(const std::string& name) const {
  std::vector<std::pair<std::string, double>> out;
  for (const std::string& spec : all(name)) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("gaitcoach " + command_ + ": --" + name + " expects NAME=NUMBER, got '" +
                       spec + "'");
    }
    const std::string text = spec.substr(eq + 1);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(v)) {
      throw InputError("gaitcoach " + command_ + ": --" + name + " " + spec.substr(0, eq) + ": '" +
                       text + "' is not a number");
    }
    out.emplace_back(spec.substr(0, eq), v);
  }
  return out;
}

double Args::positive(const std::string& name) const {
  const double v = number(name);
  if (!(v > 0)) {
    throw InputError("gaitcoach " + command_ + ": --" + name + " must be > 0, got " + str(name));
  }
  return v;
}

long Args::integer(const std::string& name, long min_value, long max_value) const {
  const std::string text = str(name);
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno != 0) {
    throw InputError("gaitcoach " + command_ + ": --" + name + " expects a whole number, got '" +
                     text + "'");
  }
  if (v < min_value || v > max_value) {
    throw InputError("gaitcoach " + command_ + ": --" + name + " must be between " +
                     std::to_string(min_value) + " and " + std::to_string(max_value) + ", got " +
                     text);
  }
  return v;
}

std::string Args::choice(const std::string& name, const std::vector<std::string>& choices) const {
  const std::string v = str(name);
  for (const auto& c : choices) {
    if (c == v) return v;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
  throw InputError("gaitcoach " + command_ + ": --" + name + " must be one of " + list + ", got '" +
                   v + "'");
}

std::string Args::help_text(const std::string& summary, const std::string& usage) const {
  std::ostringstream out;
  out << "usage: gaitcoach " << command_ << " " << usage << "\n\n" << summary << "\n\nflags:\n";
  for (const auto& s : specs_) {
    std::string left = "  --" + s.name + (s.value_name.empty() ? "" : " " + s.value_name);
    if (left.size() < 30)
      left.resize(30, ' ');
    else
      left += "\n" + std::string(30, ' ');
    out << left << s.help;
    if (!s.default_value.empty()) out << " (default: " << s.default_value << ")";
    if (s.repeatable) out << " (repeatable)";
    out << "\n";
  }
  out << "  --help                      this text\n";
  return out.str();
}

}  // namespace gaitcoach::cli
