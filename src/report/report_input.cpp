#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_read.h"
#include "report/report.h"

namespace ml {

namespace fs = std::filesystem;

namespace {

std::string string_field(const nlohmann::json& j, const char* key, const std::string& where, bool required) {
  if (!j.contains(key)) {
    if (required) fail("{}: missing \"{}\"", where, key);
    return {};
  }
  if (!j[key].is_string()) fail("{}: \"{}\" must be a string", where, key);
  return j[key].get<std::string>();
}

std::string resolve(const fs::path& base, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (base / p).lexically_normal().string();
}

}  // namespace

void read_runs_file(const std::string& path, ReportInput& input) {
  const std::string text = read_regular_file(path, size_t(64) << 20, "runs file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    fail("runs file '{}': not valid JSON (byte {}): {}", path, e.byte, e.what());
  }
  if (!j.is_object() || !j.contains("manylight_runs"))
    fail("runs file '{}': expected an object with \"manylight_runs\": 1 and \"runs\"", path);
  if (!j["manylight_runs"].is_number_integer() || j["manylight_runs"].get<int>() != 1)
    fail("runs file '{}': \"manylight_runs\" must be 1 (the version this reader knows)", path);
  const fs::path base = fs::path(path).parent_path();
  const std::string where = fmt::format("runs file '{}'", path);
  if (input.title == ReportInput{}.title && j.contains("title")) input.title = string_field(j, "title", where, false);
  if (input.reference.empty()) input.reference = resolve(base, string_field(j, "reference", where, false));
  if (input.regions.empty()) input.regions = resolve(base, string_field(j, "regions", where, false));
  if (!j.contains("runs") || !j["runs"].is_array()) fail("{}: \"runs\" must be a list", where);
  size_t i = 0;
  for (const auto& r : j["runs"]) {
    const std::string at = fmt::format("{}, run {}", where, ++i);
    if (!r.is_object()) fail("{}: must be an object", at);
    for (const auto& [key, value] : r.items()) {
      (void)value;
      // "seconds" and "relmse" are bench_table.py's medians, for the plots; the page measures again.
      if (key != "label" && key != "series" && key != "image" && key != "stats" && key != "time_limit" &&
          key != "command" && key != "seconds" && key != "relmse")
        fail("{}: unknown key \"{}\" (label, series, image, stats, time_limit, command, seconds, relmse)", at, key);
    }
    ReportRun run;
    run.image = resolve(base, string_field(r, "image", at, true));
    run.label = string_field(r, "label", at, false);
    if (run.label.empty()) run.label = fs::path(run.image).filename().string();
    run.series = string_field(r, "series", at, false);
    run.stats_json = resolve(base, string_field(r, "stats", at, false));
    run.command = string_field(r, "command", at, false);
    if (r.contains("time_limit")) {
      if (!r["time_limit"].is_number() || !(r["time_limit"].get<double>() >= 0))
        fail("{}: \"time_limit\" must be a non-negative number of seconds", at);
      run.time_limit = r["time_limit"].get<double>();
    }
    input.runs.push_back(run);
  }
}

ReportRun run_for_image(const std::string& image) {
  ReportRun run;
  run.image = image;
  run.label = fs::path(image).filename().string();
  const fs::path stem = fs::path(image).replace_extension();
  for (const char* ext : {".json", ".stats.json"}) {
    const fs::path p = fs::path(stem.string() + ext);
    if (fs::is_regular_file(p)) {
      run.stats_json = p.string();
      break;
    }
  }
  return run;
}

CropRect parse_crop(const std::string& text) {
  CropRect c;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &c.x, &c.y, &c.width, &c.height, &extra) != 4 || c.x < 0 ||
      c.y < 0 || c.width <= 0 || c.height <= 0)
    fail("--crop '{}': expected x,y,width,height (pixels, width and height positive)", text);
  c.label = fmt::format("crop {},{} {}x{}", c.x, c.y, c.width, c.height);
  return c;
}

}  // namespace ml
