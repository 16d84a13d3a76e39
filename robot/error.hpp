#pragma once

#include <stdexcept>
#include <string>

namespace gaitcoach::robot {

// Bad input from a user or a peer (a file, a flag, a socket message). The message is one
// sentence naming what and where; the command line prints it and exits non-zero.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gaitcoach::robot
