// Figures every render reports: time per stage, rays cast, samples, rejected samples, and
// method-specific counts (VPLs, cut sizes). Counters are atomics that workers add to once per
// tile, so contention is negligible.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>

namespace ml {

struct RenderStats {
  std::atomic<uint64_t> camera_rays{0};
  std::atomic<uint64_t> closest_rays{0};  // all closest-hit queries, camera rays included
  std::atomic<uint64_t> shadow_rays{0};
  std::atomic<uint64_t> samples{0};
  std::atomic<uint64_t> rejected_samples{0};  // NaN, Inf or negative: never written
  std::map<std::string, double> seconds;      // stage name -> wall-clock seconds
  std::map<std::string, double> values;       // method figures ("vpls", "avg_cut_size", ...)
  std::map<std::string, std::string> settings;  // parameters chosen for the user (budget defaults, auto)
  int passes = 0;
  int spp = 0;

  void add_seconds(const std::string& stage, double s) { seconds[stage] += s; }
  double total_seconds() const;
  std::string summary_line() const;
  std::string to_json() const;
};

// Wall-clock timer for stages.
class Timer {
 public:
  Timer() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  void reset() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Per-tile counts, added to RenderStats once per tile.
struct LocalCounts {
  uint64_t camera_rays = 0, closest_rays = 0, shadow_rays = 0, samples = 0, rejected = 0;
  void flush(RenderStats& s) const {
    s.camera_rays += camera_rays;
    s.closest_rays += closest_rays;
    s.shadow_rays += shadow_rays;
    s.samples += samples;
    s.rejected_samples += rejected;
  }
};

}  // namespace ml
