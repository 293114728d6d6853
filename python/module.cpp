// The `manylight` Python module (pybind11): renders through the command line's own code
// (render/render_setup.h, render/render_loop.h), images as float32 numpy arrays, statistics
// as dicts, VPL sets as structured arrays, image comparison as `manylight compare` prints it,
// and the HTML comparison report. ml::Error becomes manylight.Error with the same message.
//   PYTHONPATH=build/python /usr/bin/python3 -c "import manylight; print(manylight.render(spp=4).shape)"
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include "core/error.h"
#include "core/image.h"
#include "numpy_image.h"
#include "render/integrator.h"
#include "render/regions.h"
#include "render/render_setup.h"
#include "render_call.h"
#include "report_call.h"

namespace py = pybind11;
using namespace ml;
using namespace ml::py_binding;

namespace {

// A scene file (or the built-in Cornell box) with its defines, checked by loading it. Each
// render reads the file again, so that it is exactly the command line's render.
struct PyScene {
  py::object path = py::none();
  py::object defines = py::none();
  int width = 0, height = 0, spp = 0;
  std::string source, description, integrator;
  size_t triangles = 0, lights = 0;
  std::vector<std::string> warnings;
};

std::vector<std::string> define_list(const py::object& defines) {
  std::vector<std::string> out;
  if (defines.is_none()) return out;
  if (py::isinstance<py::dict>(defines)) {
    for (auto [k, v] : defines.cast<py::dict>()) out.push_back(std::string(py::str(k)) + "=" + std::string(py::str(v)));
    return out;
  }
  for (const auto& d : defines) out.push_back(py::str(d));
  return out;
}

std::string fspath(const py::object& p) { return py::str(py::module_::import("os").attr("fspath")(p)); }

PyScene load(const py::object& path, const py::object& defines) {
  PyScene s;
  s.path = path.is_none() ? py::object(py::none()) : py::object(py::str(fspath(path)));
  s.defines = defines;
  const std::string file = path.is_none() ? std::string() : fspath(path);
  const std::vector<std::string> d = define_list(defines);
  Scene scene;
  {
    py::gil_scoped_release release;
    scene = load_scene_with_defines(file, d);
    scene.build();
  }
  s.width = scene.film.width;
  s.height = scene.film.height;
  s.spp = scene.spp;
  s.source = scene.source;
  s.integrator = scene.integrator.type;
  s.triangles = scene.triangle_count();
  s.lights = scene.lights.size();
  s.description = scene.to_string();
  s.warnings = scene.warnings.list();
  return s;
}

py::dict errors_dict(const ImageErrors& e) {
  py::dict d;
  d["relmse"] = e.rel_mse;
  d["rmse"] = e.rmse;
  d["mae"] = e.mae;
  d["pixels"] = e.pixels;
  d["nonfinite_pixels"] = e.nonfinite_pixels;
  return d;
}

// manylight.compare: the figures and the line `manylight compare` prints for them.
py::dict compare(const py::object& image, const py::object& reference, const py::object& regions) {
  const Image img = array_to_image(image, "image"), ref = array_to_image(reference, "reference");
  const ImageErrors e = compare_images(img, ref);
  py::dict d = errors_dict(e);
  std::string line = fmt::format("relmse={:.6e} rmse={:.6e} mae={:.6e}", e.rel_mse, e.rmse, e.mae);
  if (!regions.is_none()) {
    const Image masks = array_to_image(regions, "regions");
    const ImageErrors c = compare_images_masked(img, ref, masks, 0), g = compare_images_masked(img, ref, masks, 1);
    d["corner"] = errors_dict(c);
    d["glossy"] = errors_dict(g);
    line += fmt::format(" relmse_corner={:.6e} corner_pixels={} relmse_glossy={:.6e} glossy_pixels={}", c.rel_mse,
                        c.pixels, g.rel_mse, g.pixels);
  }
  d["line"] = line;
  return d;
}

}  // namespace

PYBIND11_MODULE(manylight, m) {
  m.doc() = "manylight: many-light global illumination renderer (instant radiosity, Lightcuts, ...)";
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<PyScene>(m, "Scene", "A scene file with its defines, as manylight.load_scene loaded it")
      .def_readonly("path", &PyScene::path, "the file (None: the built-in Cornell box)")
      .def_readonly("defines", &PyScene::defines, "the -D defines")
      .def_readonly("width", &PyScene::width)
      .def_readonly("height", &PyScene::height)
      .def_readonly("spp", &PyScene::spp, "the scene's sampler")
      .def_readonly("source", &PyScene::source)
      .def_readonly("integrator", &PyScene::integrator, "the scene's <integrator> type")
      .def_readonly("triangles", &PyScene::triangles)
      .def_readonly("lights", &PyScene::lights)
      .def_readonly("warnings", &PyScene::warnings)
      .def("__str__", [](const PyScene& s) { return s.description; })
      .def("__repr__", [](const PyScene& s) {
        return fmt::format("<manylight.Scene {} {}x{}, {} triangles, {} lights>", s.source, s.width, s.height,
                           s.triangles, s.lights);
      });
  m.def("load_scene", &load, py::arg("path") = py::none(), py::arg("defines") = py::none(),
        "Loads and builds a scene (Mitsuba XML, OBJ; None: the built-in Cornell box) with defines\n"
        "({'name': value} or ['name=value']), as `manylight info`; raises manylight.Error.");

  bind_render(m);

  m.def("compare", &compare, py::arg("image"), py::arg("reference"), py::arg("regions") = py::none(),
        "relMSE, RMSE, MAE of two (H, W, 3) arrays, as `manylight compare`; 'line' is its output line.\n"
        "regions: a `manylight regions` mask array, adding the corner and glossy figures.");
  m.def(
      "read_image",
      [](const py::object& path) {
        const std::string p = fspath(path);
        return image_to_array(read_image(p));
      },
      py::arg("path"), "Reads an image (EXR, PFM, PNG, JPEG, HDR, TGA) as a float32 (H, W, 3) array");
  m.def(
      "write_image",
      [](const py::object& path, const py::object& image, float exposure) {
        write_image(fspath(path), array_to_image(image, "image"), exposure);
      },
      py::arg("path"), py::arg("image"), py::arg("exposure") = 0.f,
      "Writes an (H, W, 3) array by extension (.exr, .pfm, .png sRGB), whole or not at all");
  m.def(
      "regions",
      [](const py::object& scene, int width, int height, float corner_radius, const py::object& defines) {
        const std::string file = scene.is_none() ? std::string() : fspath(scene);
        const std::vector<std::string> d = define_list(defines);
        Image masks;
        {
          py::gil_scoped_release release;
          Scene s = load_scene_with_defines(file, d);
          apply_film_size(s, width, height);
          s.build();
          RegionOptions o;
          o.corner_radius = corner_radius;
          masks = classify_regions(s, o);
        }
        return image_to_array(std::move(masks));
      },
      py::arg("scene") = py::none(), py::arg("width") = -1, py::arg("height") = -1, py::arg("corner_radius") = 0.05f,
      py::arg("defines") = py::none(), "The corner / glossy / covered masks (R, G, B) of `manylight regions`");
  m.def(
      "methods",
      [] {
        std::vector<std::string> names;
        for (const auto& e : integrator_table()) names.push_back(e.name);
        return names;
      },
      "The --method names");
  bind_report(m);
}
