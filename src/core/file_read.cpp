#include "core/file_read.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace ml {

namespace {

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

void check_stat(const struct stat& st, const std::string& path, uint64_t max_bytes, const std::string& what) {
  if (!S_ISREG(st.st_mode)) fail("{} '{}' is {}, not a regular file", what, path, kind_of(st.st_mode));
  if (uint64_t(st.st_size) > max_bytes)
    fail("{} '{}' is {} bytes, more than the limit of {} bytes", what, path, uint64_t(st.st_size), max_bytes);
}

}  // namespace

std::string read_regular_file(const std::string& path, uint64_t max_bytes, const std::string& what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fail("{} '{}' cannot be read: {}", what, path, std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    fail("{} '{}' cannot be read: {}", what, path, std::strerror(e));
  }
  try {
    check_stat(st, path, max_bytes, what);
  } catch (...) {
    ::close(fd);
    throw;
  }
  std::string out(size_t(st.st_size), '\0');
  size_t got = 0;
  while (got < out.size()) {
    ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      fail("{} '{}': read error: {}", what, path, std::strerror(e));
    }
    if (n == 0) break;  // shrank while reading: what is there
    got += size_t(n);
  }
  ::close(fd);
  out.resize(got);
  return out;
}

}  // namespace ml
