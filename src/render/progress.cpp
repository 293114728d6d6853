#include "render/progress.h"

#include <algorithm>
#include <atomic>
#include <cstdio>

#include <fmt/format.h>

namespace ml {

namespace {
std::atomic<ProgressBar*> g_active{nullptr};
std::atomic<const char*> g_stage{nullptr};
}  // namespace

ProgressBar::ProgressBar(std::string label, bool enabled) : label_(std::move(label)), enabled_(enabled) {
  if (enabled_) g_active.store(this);
}

ProgressBar::~ProgressBar() {
  done();
  ProgressBar* self = this;
  g_active.compare_exchange_strong(self, nullptr);
}

void progress_stage(const char* stage) {
  g_stage.store(stage);
  ProgressBar* bar = g_active.load();
  if (!bar || !bar->enabled_) return;
  std::lock_guard<std::mutex> lock(bar->mutex_);
  if (!bar->finished_) bar->draw(bar->last_fraction_);
}

void ProgressBar::update(double fraction) {
  if (!enabled_) return;
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;  // another thread is drawing: skip, never wait
  double t = timer_.seconds();
  if (t - last_draw_ < 0.1) return;
  last_draw_ = t;
  draw(fraction);
}

void ProgressBar::draw(double fraction) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  last_fraction_ = fraction;
  const char* stage = g_stage.load();
  constexpr int kWidth = 40;
  int filled = int(fraction * kWidth);
  double t = timer_.seconds();
  std::string eta = fraction > 0 ? fmt::format("{:.1f}s", t / fraction - t) : "?";
  std::string bar = std::string(size_t(filled), '+') + std::string(size_t(kWidth - filled), ' ');
  // The stage, padded so that a shorter one overwrites a longer one on the same line.
  std::fprintf(stderr, "\r%s [%s] %3d%% (%.1fs|%s) %-40s", label_.c_str(), bar.c_str(), int(fraction * 100), t,
               eta.c_str(), stage ? stage : "");
  std::fflush(stderr);
}

void ProgressBar::done() {
  if (!enabled_ || finished_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  draw(1.0);
  std::fprintf(stderr, "\n");
  finished_ = true;
}

}  // namespace ml
