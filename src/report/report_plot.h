// The error-against-time plot of the report: inline SVG, log-log, one line per series.
#pragma once
#include <string>
#include <vector>

namespace ml {

struct PlotPoint {
  double seconds, rel_mse;
};
struct PlotSeries {
  std::string name;
  std::vector<PlotPoint> points;  // any order; drawn sorted by time
};

// An <svg> element (empty string when no series has two points at distinct positive times
// with positive errors: nothing to plot).
std::string error_time_svg(const std::vector<PlotSeries>& series);

// Text for HTML content and attribute values: < > & " escaped.
std::string html_escape(const std::string& s);

}  // namespace ml
