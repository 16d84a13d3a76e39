#include "robot/io/atomic_write.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <string>

#include "robot/error.hpp"

namespace gaitcoach::robot {
namespace {

// Distinct temporary names for concurrent writers in one process (threads) and across
// processes (pid), so two writers of the same path never share a temporary file.
std::filesystem::path temporary_beside(const std::filesystem::path& path) {
  static std::atomic<unsigned long> counter{0};
  const std::string name = "." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) +
                           "-" + std::to_string(counter.fetch_add(1));
  return path.parent_path() / name;
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what, int err) {
  throw InputError("cannot write '" + path.string() + "': " + what + " (" + std::strerror(err) +
                   ")");
}

// The test hook GAITCOACH_KILL_WRITING=NAME: the process kills itself (SIGKILL) half-way through
// writing the temporary file of a file named NAME, as a crash or a power cut would stop it.
bool killed_while_writing(const std::filesystem::path& path) {
  const char* name = std::getenv("GAITCOACH_KILL_WRITING");
  return name != nullptr && path.filename() == name;
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  if (path.filename().empty())
    throw InputError("cannot write '" + path.string() + "': no file name");
  const auto tmp = temporary_beside(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot create a temporary file in its directory", errno);
  if (killed_while_writing(path)) {
    if (::write(fd, bytes.data(), bytes.size() / 2) >= 0) ::fsync(fd);
    ::raise(SIGKILL);
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail(path, "write failed", err);
    }
    done += static_cast<std::size_t>(n);
  }
  // Without fsync a crash after rename could leave an empty file under the final name.
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "flush failed", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "rename failed", err);
  }
}

void remove_stale_temporaries(const std::filesystem::path& dir) {
  static const std::regex temporary(R"(\..+\.tmp-(\d+)-\d+)");
  std::error_code ec;
  std::filesystem::recursive_directory_iterator it(
      dir, std::filesystem::directory_options::skip_permission_denied, ec);
  for (; !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    std::smatch match;
    const std::string name = it->path().filename().string();
    std::error_code type_error;
    if (!it->is_regular_file(type_error) || !std::regex_match(name, match, temporary)) continue;
    const long pid = std::strtol(match[1].str().c_str(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      std::filesystem::remove(it->path(), ignored);
    }
  }
}

}  // namespace gaitcoach::robot
