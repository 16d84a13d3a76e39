#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace gaitcoach::robot {

// The whole of a file a user gave, as bytes. Throws InputError with one sentence naming the
// path: "<path>: missing" (with " (<missing_hint>)" when one is given) when there is nothing
// there, "<path>: is a directory, not a file", or "<path>: cannot read: <the system's reason>"
// (a symlink loop, no permission, an I/O error).
std::string read_text_file(const std::filesystem::path& path, std::string_view missing_hint = {});

}  // namespace gaitcoach::robot
