// A file written whole or not at all. The data goes to a temporary file beside the target,
// created exclusively (O_CREAT | O_EXCL | O_NOFOLLOW: never an existing file or a symlink an
// attacker planted) under an unpredictable name, and commit() renames it over the target
// (atomic on POSIX file systems); a temporary that was not committed is removed when the
// object goes, and by remove_pending_temporaries() (signal handlers, fatal exits).
#pragma once
#include <cstddef>
#include <string>

namespace ml {

class AtomicFile {
 public:
  // Throws ml::Error naming `target` when the temporary cannot be created.
  explicit AtomicFile(const std::string& target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  int fd() const { return fd_; }
  const std::string& target() const { return target_; }
  const std::string& temp_path() const { return temp_; }
  // Writes all of data at the current offset, or throws.
  void write(const void* data, size_t n);
  // Closes the temporary (checking for write errors) and renames it over the target.
  void commit();

  // Refuses, with an error naming `what` and the path, a target that cannot be written: its
  // folder missing or not a folder or not writable, or the target itself a folder. Removes the
  // temporaries of this target that a killed process of this host left (SIGKILL cannot be
  // caught; the temporary's name, "<target>.tmp-<host>-<pid>-<random>", says whose it was).
  static void check_writable(const std::string& target, const std::string& what);

 private:
  std::string target_, temp_;
  int fd_ = -1;
  bool committed_ = false;
};

// Removes every temporary not yet committed (async-signal-safe: unlink only).
void remove_pending_temporaries();

}  // namespace ml
