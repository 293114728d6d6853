#include "core/atomic_file.h"

#include <fcntl.h>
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

}  // namespace

AtomicFile::AtomicFile(const std::string& target) : target_(target) {
  for (int attempt = 0; attempt < 16; ++attempt) {
    temp_ = fmt::format("{}.tmp-{}", target, random_suffix());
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
}

void remove_pending_temporaries() {
  for (size_t i = 0; i < kSlots; ++i)
    if (g_used[i].load()) ::unlink(g_paths[i].data());
}

}  // namespace ml
