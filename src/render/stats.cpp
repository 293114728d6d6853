#include "render/stats.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

namespace ml {

double RenderStats::total_seconds() const {
  auto it = seconds.find("total");
  if (it != seconds.end()) return it->second;
  double t = 0;
  for (const auto& [k, v] : seconds) t += v;
  return t;
}

static std::string human_count(double v) {
  if (v >= 1e9) return fmt::format("{:.2f}G", v / 1e9);
  if (v >= 1e6) return fmt::format("{:.2f}M", v / 1e6);
  if (v >= 1e4) return fmt::format("{:.1f}k", v / 1e3);
  return fmt::format("{}", v);
}

std::string RenderStats::summary_line() const {
  std::string s = fmt::format("{:.3f}s total", total_seconds());
  for (const auto& [k, v] : seconds)
    if (k != "total") s += fmt::format(" | {} {:.3f}s", k, v);
  s += fmt::format(" | {} spp in {} passes | rays: {} camera, {} closest, {} shadow", spp, passes,
                   human_count(double(camera_rays)), human_count(double(closest_rays)), human_count(double(shadow_rays)));
  for (const auto& [k, v] : values) s += fmt::format(" | {} {}", k, human_count(v));
  if (!settings.empty()) {
    s += " | defaults:";
    for (const auto& [k, v] : settings) s += fmt::format(" {}={}", k, v);
  }
  if (rejected_samples) s += fmt::format(" | {} NaN/Inf/negative samples rejected", uint64_t(rejected_samples));
  return s;
}

std::string RenderStats::to_json() const {
  nlohmann::ordered_json j;
  j["total_seconds"] = total_seconds();
  j["seconds"] = seconds;
  j["spp"] = spp;
  j["passes"] = passes;
  j["camera_rays"] = uint64_t(camera_rays);
  j["closest_rays"] = uint64_t(closest_rays);
  j["shadow_rays"] = uint64_t(shadow_rays);
  j["samples"] = uint64_t(samples);
  j["rejected_samples"] = uint64_t(rejected_samples);
  j["values"] = values;
  if (!settings.empty()) j["settings"] = settings;
  return j.dump(2);
}

}  // namespace ml
