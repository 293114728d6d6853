#include "report/report_plot.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace ml {

namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

}  // namespace

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string error_time_svg(const std::vector<PlotSeries>& input) {
  std::vector<PlotSeries> series;
  for (PlotSeries s : input) {
    std::erase_if(s.points, [](const PlotPoint& p) { return !(p.seconds > 0 && p.rel_mse > 0) || !std::isfinite(p.rel_mse); });
    std::sort(s.points.begin(), s.points.end(), [](const PlotPoint& a, const PlotPoint& b) { return a.seconds < b.seconds; });
    if (!s.points.empty()) series.push_back(std::move(s));
  }
  const bool worth_it = std::any_of(series.begin(), series.end(), [](const PlotSeries& s) {
    return s.points.size() >= 2 && s.points.front().seconds < s.points.back().seconds;
  });
  if (!worth_it) return {};
  double t0 = INFINITY, t1 = 0, e0 = INFINITY, e1 = 0;
  for (const auto& s : series)
    for (const auto& p : s.points) {
      t0 = std::min(t0, p.seconds), t1 = std::max(t1, p.seconds);
      e0 = std::min(e0, p.rel_mse), e1 = std::max(e1, p.rel_mse);
    }
  // Whole decades around the data.
  const double lx0 = std::floor(std::log10(t0)), lx1 = std::max(lx0 + 1, std::ceil(std::log10(t1)));
  const double ly0 = std::floor(std::log10(e0)), ly1 = std::max(ly0 + 1, std::ceil(std::log10(e1)));
  const double left = 70, top = 20, width = 520, height = 320, legend_w = 260;
  const auto X = [&](double t) { return left + (std::log10(t) - lx0) / (lx1 - lx0) * width; };
  const auto Y = [&](double e) { return top + (ly1 - std::log10(e)) / (ly1 - ly0) * height; };
  std::string svg = fmt::format(
      "<svg id=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-size=\"12\" "
      "font-family=\"sans-serif\">\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#fff\" stroke=\"#888\"/>\n",
      left + width + legend_w, top + height + 50, left, top, width, height);
  for (double d = lx0; d <= lx1 + 1e-9; ++d) {
    const double x = X(std::pow(10.0, d));
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#ddd\"/>"
                       "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">1e{4:g}</text>\n",
                       x, top, top + height, top + height + 16, d);
  }
  for (double d = ly0; d <= ly1 + 1e-9; ++d) {
    const double y = Y(std::pow(10.0, d));
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"#ddd\"/>"
                       "<text x=\"{3}\" y=\"{4:.1f}\" text-anchor=\"end\">1e{5:g}</text>\n",
                       left, y, left + width, left - 6, y + 4, d);
  }
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">time (s)</text>\n", left + width / 2,
                     top + height + 36);
  svg += fmt::format("<text x=\"16\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">relMSE</text>\n",
                     top + height / 2, top + height / 2);
  for (size_t i = 0; i < series.size(); ++i) {
    const char* colour = kColours[i % std::size(kColours)];
    std::string path;
    for (const auto& p : series[i].points) path += fmt::format("{}{:.1f},{:.1f}", path.empty() ? "M" : " L", X(p.seconds), Y(p.rel_mse));
    svg += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"/>\n", path, colour);
    for (const auto& p : series[i].points)
      svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"{}\"><title>{}: {:.3f} s, relMSE {:.6e}</title></circle>\n",
                         X(p.seconds), Y(p.rel_mse), colour, html_escape(series[i].name), p.seconds, p.rel_mse);
    const double ly = top + 10 + 18 * double(i);
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\" stroke-width=\"3\"/>"
                       "<text x=\"{4}\" y=\"{5}\">{6}</text>\n",
                       left + width + 12, ly, left + width + 36, colour, left + width + 42, ly + 4, html_escape(series[i].name));
  }
  return svg + "</svg>\n";
}

}  // namespace ml
