#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace gaitcoach::robot {

// Writes bytes to a temporary file beside `path`, flushes it to disk and renames it over `path`,
// so a reader sees either the old file or the complete new one, never a half-written file.
// Throws InputError naming the path when the directory is missing or not writable; the
// temporary file is removed on failure. For tests of that promise, the environment variable
// GAITCOACH_KILL_WRITING=NAME makes the process kill itself (SIGKILL) half-way through writing
// the temporary file of any file named NAME.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// Removes, in `dir` and below it, the temporary files write_file_atomic left when its process
// was killed before the rename (those of a process still running are left alone).
void remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace gaitcoach::robot
