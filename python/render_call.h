// manylight.render / render_result / vpls: a render from Python through the command line's own
// set-up (render/render_setup.h) and render loop, on a thread of its own so that the caller's
// thread, with the GIL released, can watch for Ctrl-C and call the progress callback.
#pragma once
#include <pybind11/pybind11.h>

namespace ml::py_binding {

void bind_render(pybind11::module_& m);

}  // namespace ml::py_binding
