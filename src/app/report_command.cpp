#include "app/report_command.h"

#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "core/error.h"
#include "report/report.h"

namespace ml {

void add_report_options(CLI::App& app, ReportArgs& a) {
  app.add_option("inputs", a.inputs, "images to compare, and/or runs files (.json) written by bench/bench_table.py --runs-json")
      ->required();
  app.add_option("--reference", a.reference, "the reference image (default: the runs file's)");
  app.add_option("-o,--output", a.output, "the page to write (.html, self-contained)")->required();
  app.add_option("--regions", a.regions, "`manylight regions` masks: crops of the corners and glossy pixels, and their relMSE");
  app.add_option("--crop", a.crops, "a region to crop in every image, x,y,width,height in pixels (repeatable)");
  app.add_option("--label", a.labels, "names of the images given directly, in order (default: their file names)");
  app.add_option("--title", a.title, "the page's title");
  app.add_option("--exposure", a.exposure, "exposure (stops) of the embedded PNGs");
}

int run_report(const ReportArgs& a) {
  ReportInput in;
  in.reference = a.reference;
  in.regions = a.regions;
  if (!a.title.empty()) in.title = a.title;
  in.exposure = a.exposure;
  size_t direct = 0;
  for (const std::string& p : a.inputs) {
    if (std::filesystem::path(p).extension() == ".json") {
      read_runs_file(p, in);
      continue;
    }
    ReportRun run = run_for_image(p);
    if (direct < a.labels.size()) run.label = a.labels[direct];
    ++direct;
    in.runs.push_back(run);
  }
  if (a.labels.size() > direct)
    fail("--label given {} times but only {} image(s) were named directly", a.labels.size(), direct);
  for (const auto& c : a.crops) in.crops.push_back(parse_crop(c));
  const size_t n = write_report(in, a.output);
  std::printf("report: %zu run(s) against %s -> %s\n", n, in.reference.c_str(), a.output.c_str());
  return 0;
}

}  // namespace ml
