#pragma once

// What the libFuzzer targets for gaitcoach's readers share (tests/fuzz/, `make fuzz`; their
// committed corpora are replayed by `make test` through replay_main.cc).
//
// A reader of a directory of files (a cycle, a demonstration, a policy) is fuzzed with one input
// holding every file: the files' texts in a fixed order, separated by kFileSeparator. Each input
// is written into a scratch folder of this process and the reader is run on it, as the command
// line would run it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "robot/error.hpp"

namespace gaitcoach::fuzz {

inline constexpr std::string_view kFileSeparator = "\n@@@@\n";

// One file of a split input: absent (no separator left for it) or its text.
struct FilePart {
  bool present = false;
  std::string text;
};

// The input split at each kFileSeparator into at most `parts` texts (the last keeps the rest).
inline std::vector<FilePart> split_files(const std::uint8_t* data, std::size_t size,
                                         std::size_t parts) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::vector<FilePart> out(parts);
  std::size_t at = 0;
  for (std::size_t i = 0; i < parts; ++i) {
    out[i].present = true;
    const std::size_t end =
        i + 1 == parts ? std::string_view::npos : input.find(kFileSeparator, at);
    if (end == std::string_view::npos) {
      out[i].text = std::string(input.substr(at));
      break;
    }
    out[i].text = std::string(input.substr(at, end - at));
    at = end + kFileSeparator.size();
  }
  return out;
}

// A folder of this process for one target, emptied of the previous input's files. On /dev/shm
// when there is one: the readers then read from memory, not the disk.
inline std::filesystem::path scratch_dir(const std::string& name) {
  // The process's folder, removed when the process exits.
  struct ProcessFolder {
    std::filesystem::path path;
    ~ProcessFolder() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const ProcessFolder folder{(std::filesystem::is_directory("/dev/shm")
                                         ? std::filesystem::path("/dev/shm")
                                         : std::filesystem::temp_directory_path()) /
                                    ("gaitcoach-fuzz-" + std::to_string(::getpid()))};
  const auto dir = folder.path / name;
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  std::filesystem::create_directories(dir);
  return dir;
}

// Writes each present part to dir/names[i].
inline void write_parts(const std::filesystem::path& dir, const std::vector<std::string>& names,
                        const std::vector<FilePart>& parts) {
  for (std::size_t i = 0; i < names.size() && i < parts.size(); ++i) {
    if (!parts[i].present) continue;
    std::ofstream out(dir / names[i], std::ios::binary);
    out.write(parts[i].text.data(), static_cast<std::streamsize>(parts[i].text.size()));
  }
}

// Runs `read`. Bad input must give an InputError with a message; any other exception escapes,
// and libFuzzer reports it as a crash; an InputError without a message traps. (A message may
// quote a line break from the file: the command line prints every error as one line.)
template <typename Read>
void expect_clear_error(Read&& read) {
  try {
    read();
  } catch (const robot::InputError& e) {
    if (std::string_view(e.what()).empty()) __builtin_trap();
  }
}

}  // namespace gaitcoach::fuzz
