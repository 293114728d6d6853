// `manylight report IMAGE|RUNS.json... --reference REF -o page.html`: the HTML comparison page
// of src/report/report.h.
#pragma once
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace ml {

struct ReportArgs {
  std::vector<std::string> inputs;  // images, and runs files (.json, bench/bench_table.py --runs-json)
  std::vector<std::string> labels;  // one per image given directly, in order (default: file names)
  std::vector<std::string> crops;   // x,y,w,h
  std::string reference, regions, output, title;
  float exposure = 0;
};

void add_report_options(CLI::App& app, ReportArgs& args);
int run_report(const ReportArgs& args);

}  // namespace ml
