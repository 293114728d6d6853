#include "numpy_image.h"

#include <cstring>
#include <memory>

#include "core/error.h"

namespace ml::py_binding {

static_assert(sizeof(RGB) == 3 * sizeof(float), "an image's pixels are packed float triples");

py::array_t<float> image_to_array(Image&& image) {
  auto* owned = new Image(std::move(image));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Image*>(p); });
  const auto h = py::ssize_t(owned->height), w = py::ssize_t(owned->width);
  const auto f = py::ssize_t(sizeof(float));
  return py::array_t<float>({h, w, py::ssize_t(3)}, {w * 3 * f, 3 * f, f},
                            reinterpret_cast<const float*>(owned->pixels.data()), free_when_done);
}

Image array_to_image(const py::handle& obj, const char* what) {
  py::array_t<float, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a || a.ndim() != 3 || a.shape(2) != 3)
    fail("{}: expected an array of shape (height, width, 3), got {}", what,
         a ? "shape " + std::string(py::str(obj.attr("shape"))) : std::string(py::str(py::type::of(obj).attr("__name__"))));
  Image img(int(a.shape(1)), int(a.shape(0)));
  std::memcpy(static_cast<void*>(img.pixels.data()), a.data(), img.pixels.size() * sizeof(RGB));
  return img;
}

}  // namespace ml::py_binding
