#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace gaitcoach::robot {

// Writes bytes to a temporary file beside `path`, flushes it to disk and renames it over `path`,
// so a reader sees either the old file or the complete new one, never a half-written file.
// Throws InputError naming the path when the directory is missing or not writable; the
// temporary file is removed on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

}  // namespace gaitcoach::robot
