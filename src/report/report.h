// `manylight report`: one self-contained HTML page (images embedded as PNG data, no network)
// that compares renders with a reference: synchronized zoom/pan over every image, flip or
// swipe between any two, false-colour relMSE maps (compare --error-image's ramp), crops of
// chosen regions (the corner and glossy pixels of `manylight regions`, or --crop rectangles),
// a table of time, relMSE and per-stage statistics (from each image's --stats-json), and an
// error-against-time plot (inline SVG, log-log) when a series has several time budgets.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace ml {

struct ReportRun {
  std::string label;       // the name shown; default: the image's file name
  std::string image;       // path
  std::string stats_json;  // --stats-json of the render; empty: none
  std::string series;      // runs of one method at several budgets share a series (the plot's lines)
  double time_limit = 0;   // the budget it was given (--time-limit), 0: none
  std::string command;     // how it was rendered, for the table
};

struct CropRect {
  int x = 0, y = 0, width = 0, height = 0;
  std::string label;
};

struct ReportInput {
  std::string title = "manylight report";
  std::string reference;  // path
  std::string regions;    // `manylight regions` masks; empty: none
  std::vector<ReportRun> runs;
  std::vector<CropRect> crops;  // besides those the regions give
  float exposure = 0;           // stops, for the PNGs
};

// The runs file the bench scripts write (bench/bench_table.py --runs-json), version 1:
//   {"manylight_runs": 1, "title": "...", "reference": "ref.exr", "regions": "regions.exr",
//    "runs": [{"label": "ir, 10 s", "series": "ir", "image": "a.exr", "stats": "a.json",
//              "time_limit": 10, "command": "manylight render ...", "seconds": 9.8,
//              "relmse": 0.01}, ...]}   (seconds, relmse: the bench's medians, not read here)
// Relative paths are relative to the runs file's folder. Adds to `input` (runs appended;
// title, reference and regions taken when `input` has none). Throws ml::Error naming the
// file and the entry for anything malformed.
void read_runs_file(const std::string& path, ReportInput& input);
// A run for an image given on the command line; its statistics are IMAGE-minus-extension
// .json or .stats.json beside it when one exists.
ReportRun run_for_image(const std::string& image);
// "x,y,w,h" -> a crop; throws ml::Error naming the option.
CropRect parse_crop(const std::string& text);

// Reads every image and statistics file (errors name them), builds the page and writes it
// atomically to `output`. Returns the number of runs.
size_t write_report(const ReportInput& input, const std::string& output);

}  // namespace ml
