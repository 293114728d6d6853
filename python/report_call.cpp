#include "report_call.h"

#include <pybind11/stl.h>

#include "core/error.h"
#include "report/report.h"

namespace ml::py_binding {

namespace py = pybind11;

namespace {

std::string fspath(const py::handle& p) { return py::str(py::module_::import("os").attr("fspath")(p)); }

size_t report(const py::object& output, const py::object& reference, const py::object& images, const py::object& runs,
              const py::object& labels, const py::object& regions, const py::object& crops, const py::object& title,
              float exposure) {
  ReportInput in;
  if (!reference.is_none()) in.reference = fspath(reference);
  if (!regions.is_none()) in.regions = fspath(regions);
  if (!title.is_none()) in.title = py::str(title);
  in.exposure = exposure;
  if (!images.is_none()) {
    size_t i = 0;
    const std::vector<std::string> names = labels.is_none() ? std::vector<std::string>() : labels.cast<std::vector<std::string>>();
    for (const auto& img : images) {
      ReportRun r = run_for_image(fspath(img));
      if (i < names.size()) r.label = names[i];
      ++i;
      in.runs.push_back(r);
    }
  }
  if (!runs.is_none()) {
    // A runs file's path, or its "runs" entries as dicts.
    if (py::isinstance<py::str>(runs) || py::hasattr(runs, "__fspath__")) {
      read_runs_file(fspath(runs), in);
    } else {
      size_t i = 0;
      for (const auto& item : runs) {
        ++i;
        const py::dict d = item.cast<py::dict>();
        for (auto [k, v] : d) {
          (void)v;
          const std::string key = py::str(k);
          if (key != "label" && key != "series" && key != "image" && key != "stats" && key != "time_limit" &&
              key != "command")
            fail("report: run {}: unknown key \"{}\" (label, series, image, stats, time_limit, command)", i, key);
        }
        if (!d.contains("image")) fail("report: run {}: missing \"image\"", i);
        ReportRun r = run_for_image(fspath(d["image"]));
        if (d.contains("label")) r.label = py::str(d["label"]);
        if (d.contains("series")) r.series = py::str(d["series"]);
        if (d.contains("stats")) r.stats_json = fspath(d["stats"]);
        if (d.contains("time_limit")) r.time_limit = d["time_limit"].cast<double>();
        if (d.contains("command")) r.command = py::str(d["command"]);
        in.runs.push_back(r);
      }
    }
  }
  if (!crops.is_none())
    for (const auto& c : crops) {
      const auto v = c.cast<std::vector<int>>();
      if (v.size() != 4) fail("report: a crop is (x, y, width, height), not {} numbers", v.size());
      in.crops.push_back(parse_crop(fmt::format("{},{},{},{}", v[0], v[1], v[2], v[3])));
    }
  const std::string out = fspath(output);
  py::gil_scoped_release release;
  return write_report(in, out);
}

}  // namespace

void bind_report(py::module_& m) {
  m.def("report", &report, py::arg("output"), py::arg("reference") = py::none(), py::arg("images") = py::none(),
        py::arg("runs") = py::none(), py::arg("labels") = py::none(), py::arg("regions") = py::none(),
        py::arg("crops") = py::none(), py::arg("title") = py::none(), py::arg("exposure") = 0.f,
        "Writes the HTML comparison page of `manylight report` to `output` (.html): images (paths, each\n"
        "with its IMAGE.json statistics when present) and/or runs (a runs file, or a list of dicts with\n"
        "image, label, series, stats, time_limit, command) against `reference`; regions: a\n"
        "`manylight regions` file; crops: (x, y, width, height) tuples. Returns the number of runs.");
}

}  // namespace ml::py_binding
