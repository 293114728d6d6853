#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <random>

#include <fmt/format.h>

#include "core/error.h"

namespace ml {

namespace {

// Temporaries not yet committed, for remove_pending_temporaries(): fixed slots of C strings
// so that a signal handler can read them without locks or allocation.
constexpr size_t kSlots = 64, kPathMax = 4096;
std::array<std::atomic<bool>, kSlots> g_used{};
std::array<std::array<char, kPathMax>, kSlots> g_paths{};

int register_temp(const std::string& path) {
  if (path.size() >= kPathMax) return -1;
  for (size_t i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_used[i].load() || !g_used[i].compare_exchange_strong(expected, true)) continue;
    std::memcpy(g_paths[i].data(), path.c_str(), path.size() + 1);
    return int(i);
  }
  return -1;  // more than kSlots at once: still removed by the destructor
}

void unregister_temp(const std::string& path) {
  for (size_t i = 0; i < kSlots; ++i)
    if (g_used[i].load() && path == g_paths[i].data()) {
      g_used[i].store(false);
      return;
    }
}

std::string random_suffix() {
  static thread_local std::mt19937_64 rng([] {
    std::random_device rd;  // the kernel's entropy: names an attacker cannot predict
    return (uint64_t(rd()) << 32) ^ rd();
  }());
  return fmt::format("{:016x}", rng());
}

// This host's name with '-' and '/' made '_' (the temporary's name is split at '-').
std::string host_tag() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0 || !host[0]) std::strcpy(host, "localhost");
  for (char* c = host; *c; ++c)
    if (*c == '/' || *c == '-') *c = '_';
  return host;
}

// "<host>-<pid>": who made a temporary, so that a later run can tell one whose process is gone
// (killed by SIGKILL, or the machine went down) from one still being written.
std::string owner_tag() { return fmt::format("{}-{}", host_tag(), ::getpid()); }

// Removes the temporaries of `target` (named "<target>.tmp-<host>-<pid>-<16 hex>") that a
// process of this host, no longer running, left behind: regular files of this user only, and
// never through a symlink (lstat and unlink act on the name itself).
void remove_stale_temporaries(const std::string& target) {
  namespace fs = std::filesystem;
  const fs::path t(target);
  fs::path dir = t.parent_path();
  if (dir.empty()) dir = ".";
  const std::string prefix = t.filename().string() + ".tmp-";
  const std::string host = host_tag();
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    // <host>-<pid>-<16 hex> after the prefix
    const std::string rest = name.substr(prefix.size());
    const size_t dash2 = rest.rfind('-');
    if (dash2 == std::string::npos || rest.size() - dash2 - 1 != 16 ||
        rest.find_first_not_of("0123456789abcdef", dash2 + 1) != std::string::npos)
      continue;
    const size_t dash1 = rest.rfind('-', dash2 - 1);
    if (dash1 == std::string::npos || rest.substr(0, dash1) != host) continue;
    const std::string pid_text = rest.substr(dash1 + 1, dash2 - dash1 - 1);
    if (pid_text.empty() || pid_text.size() > 9 || pid_text[0] == '0' ||
        pid_text.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const pid_t pid = pid_t(std::stol(pid_text));
    if (pid <= 0 || pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    struct stat st {};
    const std::string path = it->path().string();
    if (::lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_uid != ::geteuid()) continue;
    ::unlink(path.c_str());
  }
}

}  // namespace

AtomicFile::AtomicFile(const std::string& target) : target_(target) {
  for (int attempt = 0; attempt < 16; ++attempt) {
    temp_ = fmt::format("{}.tmp-{}-{}", target, owner_tag(), random_suffix());
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ >= 0) {
      register_temp(temp_);
      return;
    }
    if (errno != EEXIST) break;
  }
  fail("cannot write '{}': cannot create a temporary file beside it ({})", target, std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) {
    ::unlink(temp_.c_str());
    unregister_temp(temp_);
  }
}

void AtomicFile::write(const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    ssize_t w = ::write(fd_, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) fail("cannot write '{}': write error ({})", target_, std::strerror(errno));
    p += w;
    n -= size_t(w);
  }
}

void AtomicFile::commit() {
  if (fd_ >= 0) {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("cannot write '{}': write error ({})", target_, std::strerror(errno));
  }
  if (::rename(temp_.c_str(), target_.c_str()) != 0)
    fail("cannot write '{}': cannot rename the temporary file '{}' over it ({})", target_, temp_,
         std::strerror(errno));
  committed_ = true;
  unregister_temp(temp_);
}

void AtomicFile::check_writable(const std::string& target, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (target.empty()) fail("{}: empty file name", what);
  if (fs::is_directory(target, ec)) fail("{} '{}' is a folder, not a file", what, target);
  fs::path parent = fs::path(target).parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::exists(parent, ec)) fail("{} '{}': folder '{}' does not exist", what, target, parent.string());
  if (!fs::is_directory(parent, ec)) fail("{} '{}': '{}' is not a folder", what, target, parent.string());
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    fail("{} '{}': folder '{}' is not writable ({})", what, target, parent.string(), std::strerror(errno));
  remove_stale_temporaries(target);
}

void remove_pending_temporaries() {
  for (size_t i = 0; i < kSlots; ++i)
    if (g_used[i].load()) ::unlink(g_paths[i].data());
}

}  // namespace ml
