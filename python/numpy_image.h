// ml::Image <-> numpy float32 arrays of shape (height, width, 3), row 0 at the top.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "core/image.h"

namespace ml::py_binding {

namespace py = pybind11;

// Takes the image over: the array views its pixels (no copy) and frees them when it goes.
py::array_t<float> image_to_array(Image&& image);
// A copy of an (H, W, 3) array of any real dtype; throws ml::Error naming `what` otherwise.
Image array_to_image(const py::handle& array, const char* what);

}  // namespace ml::py_binding
