// SPDX-License-Identifier: Apache-2.0
#include "read_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace corral::scenario {
namespace {

/// Closes a file descriptor when it goes out of scope.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

const char* kind(mode_t m) {
  if (S_ISDIR(m)) return "a directory, not a file";
  if (S_ISFIFO(m)) return "not a regular file (a FIFO)";
  if (S_ISCHR(m)) return "not a regular file (a character device)";
  if (S_ISBLK(m)) return "not a regular file (a block device)";
  if (S_ISSOCK(m)) return "not a regular file (a socket)";
  return "not a regular file";
}

std::string mib(std::size_t bytes) {
  return std::to_string(bytes >> 20) + " MiB";
}

}  // namespace

std::optional<std::string> read_regular_file(const std::string& path, std::size_t max_bytes,
                                             std::string& why) {
  // O_NONBLOCK: opening a FIFO with no writer would otherwise wait forever.
  const Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)};
  if (f.fd < 0) {
    why = errno == ENOENT    ? "no such file"
          : errno == ENOTDIR ? "no such file (a part of the path is not a directory)"
                             : std::string("cannot be opened (") + std::strerror(errno) + ")";
    return std::nullopt;
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    why = std::string("cannot be read (") + std::strerror(errno) + ")";
    return std::nullopt;
  }
  if (!S_ISREG(st.st_mode)) {
    why = kind(st.st_mode);
    return std::nullopt;
  }
  if (static_cast<std::size_t>(st.st_size) > max_bytes) {
    why = "larger than " + mib(max_bytes) + " (" + std::to_string(st.st_size) + " bytes)";
    return std::nullopt;
  }
  std::string text;
  text.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  char extra = 0;
  for (;;) {
    // One byte beyond the size fstat gave: a file that grows while read is still capped.
    char* to = got < text.size() ? &text[got] : &extra;
    const std::size_t want = got < text.size() ? text.size() - got : 1;
    const ssize_t n = ::read(f.fd, to, want);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      why = std::string("cannot be read (") + std::strerror(errno) + ")";
      return std::nullopt;
    }
    if (n == 0) break;
    if (got >= text.size()) {
      if (got + 1 > max_bytes) {
        why = "larger than " + mib(max_bytes);
        return std::nullopt;
      }
      text.push_back(extra);
      got += 1;
      continue;
    }
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  return text;
}

}  // namespace corral::scenario
