// manylight.report: the HTML comparison page of `manylight report` (src/report/report.h).
#pragma once
#include <pybind11/pybind11.h>

namespace ml::py_binding {

void bind_report(pybind11::module_& m);

}  // namespace ml::py_binding
