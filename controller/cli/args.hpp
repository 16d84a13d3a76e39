#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "controller/cli/uses.hpp"

namespace gaitcoach::cli {

// A declared flag of one subcommand. Flags are `--name VALUE` or `--name=VALUE`; switches
// (takes_value = false) are `--name`.
struct FlagSpec {
  std::string name;
  std::string value_name;  // empty for a switch
  std::string help;
  std::string default_value;  // shown in --help; empty for none
  bool repeatable = false;
};

// Parsed flags. Every accessor that converts a value names the flag in its error.
class Args {
 public:
  Args(std::string command, std::vector<FlagSpec> specs);

  // Throws InputError for an unknown flag, a missing value or a repeated single flag.
  void parse(const std::vector<std::string>& argv);

  bool has(const std::string& name) const;
  bool declared(const std::string& name) const;
  std::string str(const std::string& name) const;  // the value, or the spec's default
  std::optional<std::string> maybe(const std::string& name) const;
  std::vector<std::string> all(const std::string& name) const;
  double number(const std::string& name) const;
  double positive(const std::string& name) const;
  // Every value of a repeatable NAME=NUMBER flag, in the order given.
  std::vector<std::pair<std::string, double>> named_numbers(const std::string& name) const;
  long integer(const std::string& name, long min_value, long max_value) const;
  std::string choice(const std::string& name, const std::vector<std::string>& choices) const;
  const std::vector<std::string>& positional() const { return positional_; }
  // Every declared flag, in the declared order, with what it stands at: the values given, else
  // the default (none for a flag without one and a switch not given; "1" for a switch given).
  std::vector<std::pair<std::string, std::vector<std::string>>> settings() const;

  // The flags as given (defaults left out), in the declared order, each as one argument
  // ("--NAME=VALUE", "--NAME" for a switch), then the positional arguments; the flags named in
  // `leave_out` are left out. What a command passes on to a run of itself (a shard).
  std::vector<std::string> given(const std::vector<std::string>& leave_out) const;

  std::string help_text(const std::string& summary, const std::string& usage) const;
  const std::string& command() const { return command_; }

 private:
  const FlagSpec& spec(const std::string& name) const;
  std::string command_;
  std::vector<FlagSpec> specs_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
};

}  // namespace gaitcoach::cli
