// write_report (report.h): reads the images and statistics, measures every run against the
// reference exactly as `manylight compare` does, and assembles the page.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/file_read.h"
#include "core/image.h"
#include "report/report.h"
#include "report/report_page.h"
#include "report/report_plot.h"

namespace ml {

namespace {

std::string base64(const std::vector<unsigned char>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    const uint32_t n = uint32_t(in[i]) << 16 | (i + 1 < in.size() ? uint32_t(in[i + 1]) << 8 : 0) |
                       (i + 2 < in.size() ? uint32_t(in[i + 2]) : 0);
    out += t[n >> 18 & 63];
    out += t[n >> 12 & 63];
    out += i + 1 < in.size() ? t[n >> 6 & 63] : '=';
    out += i + 2 < in.size() ? t[n & 63] : '=';
  }
  return out;
}

std::string png_data_uri(const std::string& what, const Image& img, float exposure) {
  return "data:image/png;base64," + base64(encode_png(what, img, exposure));
}

Image crop_of(const Image& img, const CropRect& c) {
  Image out(c.width, c.height);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) out.at(x, y) = img.at(c.x + x, c.y + y);
  return out;
}

// The square window (a quarter of the smaller side, at least 8 pixels) holding the most
// pixels of `channel` of the regions masks; none when the mask selects no pixel.
std::optional<CropRect> densest_window(const Image& masks, int channel, const char* label) {
  const int w = masks.width, h = masks.height;
  const int side = std::max(8, std::min(w, h) / 4);
  if (side > w || side > h) return std::nullopt;
  std::vector<int64_t> sum(size_t(w + 1) * size_t(h + 1), 0);  // summed-area table
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      sum[size_t(y + 1) * (w + 1) + x + 1] = (masks.at(x, y)[channel] > 0.5f) + sum[size_t(y) * (w + 1) + x + 1] +
                                             sum[size_t(y + 1) * (w + 1) + x] - sum[size_t(y) * (w + 1) + x];
  const auto count = [&](int x, int y) {
    return sum[size_t(y + side) * (w + 1) + x + side] - sum[size_t(y) * (w + 1) + x + side] -
           sum[size_t(y + side) * (w + 1) + x] + sum[size_t(y) * (w + 1) + x];
  };
  int64_t best = 0;
  CropRect r;
  const int step = std::max(1, side / 4);
  for (int y = 0; y + side <= h; y += step)
    for (int x = 0; x + side <= w; x += step)
      if (count(x, y) > best) best = count(x, y), r = CropRect{x, y, side, side, ""};
  if (best == 0) return std::nullopt;
  r.label = fmt::format("{} ({} of {} pixels)", label, best, int64_t(side) * side);
  return r;
}

// The window where the first run's error against the reference is largest.
CropRect worst_window(const Image& img, const Image& ref) {
  Image err(ref.width, ref.height);
  for (size_t i = 0; i < ref.pixels.size(); ++i) {
    double e = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = double(img.pixels[i][c]) - ref.pixels[i][c];
      e += std::isfinite(d) ? d * d / (double(ref.pixels[i][c]) * ref.pixels[i][c] + 0.01) : 1.0;
    }
    err.pixels[i] = RGB(float(e), 0, 0);
  }
  const int side = std::max(1, std::min({ref.width, ref.height, std::max(8, std::min(ref.width, ref.height) / 4)}));
  double best = -1;
  CropRect r{0, 0, side, side, ""};
  const int step = std::max(1, side / 4);
  for (int y = 0; y + side <= ref.height; y += step)
    for (int x = 0; x + side <= ref.width; x += step) {
      double s = 0;
      for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i) s += err.at(x + i, y + j).r;
      if (s > best) best = s, r.x = x, r.y = y;
    }
  r.label = "largest error of the first run";
  return r;
}

struct RunData {
  ReportRun run;
  Image image;
  ImageErrors errors;
  std::optional<ImageErrors> corner, glossy;
  nlohmann::ordered_json stats;  // null without a stats file
};

double stat_number(const nlohmann::ordered_json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

std::string fixed3(double v) { return std::isnan(v) ? "n/a" : fmt::format("{:.3f}", v); }
std::string relmse_text(double v) { return fmt::format("{:.6e}", v); }

}  // namespace

size_t write_report(const ReportInput& in, const std::string& output) {
  if (in.reference.empty()) fail("report: no reference image (give --reference, or \"reference\" in the runs file)");
  if (in.runs.empty()) fail("report: no images to compare (give IMAGE... or a runs file)");
  if (std::filesystem::path(output).extension() != ".html")
    fail("report: output '{}' must end in .html (one self-contained page is written)", output);
  AtomicFile::check_writable(output, "report -o");
  const Image ref = read_image(in.reference);
  const int W = ref.width, H = ref.height;
  Image masks;
  if (!in.regions.empty()) {
    masks = read_image(in.regions);
    if (masks.width != W || masks.height != H)
      fail("report: regions '{}' are {}x{} but the reference '{}' is {}x{}", in.regions, masks.width, masks.height,
           in.reference, W, H);
  }
  std::vector<RunData> runs;
  for (const ReportRun& r : in.runs) {
    RunData d;
    d.run = r;
    d.image = read_image(r.image);
    try {
      d.errors = compare_images(d.image, ref);
      if (!in.regions.empty()) {
        d.corner = compare_images_masked(d.image, ref, masks, 0);
        d.glossy = compare_images_masked(d.image, ref, masks, 1);
      }
    } catch (const Error& e) {
      fail("comparing '{}' with reference '{}': {}", r.image, in.reference, e.what());
    }
    if (!r.stats_json.empty()) {
      try {
        d.stats = nlohmann::ordered_json::parse(read_regular_file(r.stats_json, size_t(16) << 20, "stats file"));
      } catch (const nlohmann::json::parse_error& e) {
        fail("stats file '{}' (of '{}'): not valid JSON: {}", r.stats_json, r.image, e.what());
      }
      if (!d.stats.is_object()) fail("stats file '{}' (of '{}'): expected a JSON object", r.stats_json, r.image);
    }
    runs.push_back(std::move(d));
  }

  // Crops: the regions' corner and glossy windows, the user's, else the worst window.
  std::vector<CropRect> crops;
  if (!in.regions.empty()) {
    if (auto c = densest_window(masks, 0, "corners")) crops.push_back(*c);
    if (auto c = densest_window(masks, 1, "glossy pixels")) crops.push_back(*c);
  }
  for (const CropRect& c : in.crops) {
    if (c.x + c.width > W || c.y + c.height > H)
      fail("--crop {},{},{},{} reaches outside the {}x{} images", c.x, c.y, c.width, c.height, W, H);
    crops.push_back(c);
  }
  if (crops.empty()) crops.push_back(worst_window(runs.front().image, ref));

  // The embedded data: every image as PNG, each run's relMSE map, the crops.
  nlohmann::ordered_json data;
  data["width"] = W;
  data["height"] = H;
  data["images"] = nlohmann::ordered_json::array();
  data["images"].push_back({{"id", "ref"}, {"label", "reference"}, {"png", png_data_uri(in.reference, ref, in.exposure)}});
  for (size_t i = 0; i < runs.size(); ++i)
    data["images"].push_back({{"id", fmt::format("run{}", i)},
                              {"label", runs[i].run.label},
                              {"relmse", relmse_text(runs[i].errors.rel_mse)},
                              {"png", png_data_uri(runs[i].run.image, runs[i].image, in.exposure)},
                              {"error", png_data_uri(runs[i].run.image, relative_error_image(runs[i].image, ref), 0)}});
  data["crops"] = nlohmann::ordered_json::array();
  for (const CropRect& c : crops)
    data["crops"].push_back({{"label", c.label}, {"x", c.x}, {"y", c.y}, {"width", c.width}, {"height", c.height}});
  std::string json = data.dump();
  for (size_t p = 0; (p = json.find("</", p)) != std::string::npos;) json.replace(p, 2, "<\\/");

  // The table: time, relMSE, stage seconds, and the method figures.
  std::vector<std::string> stages, figures;
  for (const RunData& d : runs) {
    if (d.stats.contains("seconds") && d.stats["seconds"].is_object())
      for (const auto& [k, v] : d.stats["seconds"].items())
        if (std::find(stages.begin(), stages.end(), k) == stages.end()) stages.push_back(k);
    if (d.stats.contains("values") && d.stats["values"].is_object())
      for (const auto& [k, v] : d.stats["values"].items())
        if (std::find(figures.begin(), figures.end(), k) == figures.end()) figures.push_back(k);
  }
  std::string table = "<table id=\"stats-table\">\n<tr><th>run</th><th>budget (s)</th><th>time (s)</th><th>relMSE</th>";
  if (!in.regions.empty()) table += "<th>relMSE corners</th><th>relMSE glossy</th>";
  table += "<th>spp</th><th>passes</th><th>shadow rays</th>";
  for (const auto& s : stages) table += "<th>" + html_escape(s) + " (s)</th>";
  for (const auto& f : figures) table += "<th>" + html_escape(f) + "</th>";
  table += "<th>image</th><th>command</th></tr>\n";
  for (const RunData& d : runs) {
    table += "<tr><td>" + html_escape(d.run.label) + "</td>";
    table += "<td>" + (d.run.time_limit > 0 ? fmt::format("{:g}", d.run.time_limit) : std::string("-")) + "</td>";
    table += "<td>" + fixed3(stat_number(d.stats, "total_seconds")) + "</td>";
    table += "<td>" + relmse_text(d.errors.rel_mse) + "</td>";
    if (!in.regions.empty()) {
      table += "<td>" + (d.corner->pixels ? relmse_text(d.corner->rel_mse) : std::string("n/a")) + "</td>";
      table += "<td>" + (d.glossy->pixels ? relmse_text(d.glossy->rel_mse) : std::string("n/a")) + "</td>";
    }
    for (const char* k : {"spp", "passes", "shadow_rays"}) {
      const double v = stat_number(d.stats, k);
      table += "<td>" + (std::isnan(v) ? std::string("n/a") : fmt::format("{:.0f}", v)) + "</td>";
    }
    for (const auto& s : stages) {
      const auto& sec = d.stats.is_object() && d.stats.contains("seconds") ? d.stats["seconds"] : nlohmann::ordered_json();
      table += "<td>" + fixed3(stat_number(sec, s.c_str())) + "</td>";
    }
    for (const auto& f : figures) {
      const auto& val = d.stats.is_object() && d.stats.contains("values") ? d.stats["values"] : nlohmann::ordered_json();
      const double v = stat_number(val, f.c_str());
      table += "<td>" + (std::isnan(v) ? std::string("n/a") : fmt::format("{:.6g}", v)) + "</td>";
    }
    table += "<td class=\"text\">" + html_escape(d.run.image) + "</td><td class=\"text\">" + html_escape(d.run.command) +
             "</td></tr>\n";
  }
  table += "</table>\n";

  // The error-against-time plot: a series per "series" name (runs without one: by label).
  std::vector<PlotSeries> series;
  for (const RunData& d : runs) {
    const std::string name = d.run.series.empty() ? d.run.label : d.run.series;
    double t = stat_number(d.stats, "total_seconds");
    if (std::isnan(t)) t = d.run.time_limit;
    auto it = std::find_if(series.begin(), series.end(), [&](const PlotSeries& s) { return s.name == name; });
    if (it == series.end()) it = series.insert(series.end(), PlotSeries{name, {}});
    it->points.push_back(PlotPoint{t, d.errors.rel_mse});
  }
  const std::string svg = error_time_svg(series);

  // The crops table: the reference's and every run's pixels, with the relMSE inside.
  std::string crop_html = "<table class=\"crops\">\n<tr><th>region</th><th>reference</th>";
  for (const RunData& d : runs) crop_html += "<th>" + html_escape(d.run.label) + "</th>";
  crop_html += "</tr>\n";
  for (size_t c = 0; c < crops.size(); ++c) {
    const CropRect& r = crops[c];
    const double scale = 160.0 / std::max(r.width, r.height);
    const int cw = std::max(1, int(std::lround(r.width * scale))), ch = std::max(1, int(std::lround(r.height * scale)));
    const auto canvas = [&](const std::string& id) {
      return fmt::format("<canvas class=\"crop\" width=\"{}\" height=\"{}\" data-crop=\"{}\" data-id=\"{}\"></canvas>",
                         cw, ch, c, id);
    };
    crop_html += fmt::format("<tr><td class=\"text\">{}<br>x {} y {}, {}x{}</td><td>{}</td>", html_escape(r.label), r.x,
                             r.y, r.width, r.height, canvas("ref"));
    const Image ref_crop = crop_of(ref, r);
    for (size_t i = 0; i < runs.size(); ++i)
      crop_html += "<td>" + canvas(fmt::format("run{}", i)) + "<br>relMSE " +
                   relmse_text(compare_images(crop_of(runs[i].image, r), ref_crop).rel_mse) + "</td>";
    crop_html += "</tr>\n";
  }
  crop_html += "</table>\n";

  std::string page = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                     html_escape(in.title) + "</title>\n<style>" + report_page_style() + "</style>\n</head>\n<body>\n";
  page += "<h1>" + html_escape(in.title) + "</h1>\n";
  page += fmt::format("<p>Reference <code>{}</code>, {}x{}, {} run(s). relMSE: mean over pixels and channels of "
                      "(x - r)&sup2; / (r&sup2; + 0.01), as <code>manylight compare</code> prints it. Scroll to zoom, "
                      "drag to pan (every view follows), double-click to reset.</p>\n",
                      html_escape(in.reference), W, H, runs.size());
  page += "<h2>Compare</h2>\n<div class=\"controls\">A <select id=\"sel-a\"></select> over B <select id=\"sel-b\"></select>"
          "<label><input type=\"radio\" name=\"mode\" value=\"swipe\" checked> swipe (move the mouse)</label>"
          "<label><input type=\"radio\" name=\"mode\" value=\"flip\"> flip</label>"
          "<button id=\"flip\">flip A/B (F)</button><label><input type=\"checkbox\" id=\"autoflip\"> auto-flip</label></div>\n"
          "<div class=\"view big\" id=\"compare-view\"></div>\n";
  page += "<h2>Images</h2>\n<div class=\"grid\" id=\"grid-images\"></div>\n";
  page += "<h2>relMSE maps</h2>\n<p class=\"legend\">Per-pixel relative squared error, log scale: blue 1e-5 (below a "
          "converged render's noise) to red 1 (a black pixel against a bright one); magenta: NaN or infinite.</p>\n"
          "<div class=\"grid\" id=\"grid-errors\"></div>\n";
  page += "<h2>Regions</h2>\n<p class=\"legend\">Click a crop to zoom every view onto it.</p>\n" + crop_html;
  page += "<h2>Time, error and statistics</h2>\n<div class=\"scroll\">\n" + table + "</div>\n";
  if (!svg.empty()) page += "<h2>Error against time</h2>\n" + svg;
  page += "<pre id=\"selfcheck\" data-status=\"pending\"></pre>\n";
  page += "<script type=\"application/json\" id=\"report-data\">" + json + "</script>\n";
  page += std::string("<script>") + report_page_script() + "</script>\n</body>\n</html>\n";

  AtomicFile file(output);
  file.write(page.data(), page.size());
  file.commit();
  return runs.size();
}

}  // namespace ml
