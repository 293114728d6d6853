// No light through closed geometry (issue 19): a closed cube of 8 shared vertices (so the
// loader builds smooth vertex normals that bend around its edges), two-sided diffuse, a small
// light inside, a floor outside. Nothing outside may be lit, by any method preset, kernel or
// compensation, nor by the path tracer. Before the fix `path` lit ~400 pixels along the edges
// and the many-light methods ~2,600 of the 64x64 image (values up to 10^3), a silent wrong image.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "core/parallel.h"
#include "integrators/many_light.h"
#include "io/loaders.h"
#include "render/render_loop.h"

namespace ml {
namespace {

namespace fs = std::filesystem;

// floor_y: the floor's height (the cube spans [-1, 1]^3); just below the cube's bottom face
// puts receivers within a sphere kernel's radius of VPLs on the far side of that face.
Scene closed_cube(float floor_y, float light_y = 0.5f) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("ml_leak_{}", ::getpid());
  fs::create_directories(dir);
  std::ofstream(dir / "cube.obj") << "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
                                     "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                                     "f 4 8 7\nf 4 7 3\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n";
  std::ofstream(dir / "scene.xml") << fmt::format(
      "<scene version=\"0.6.0\">\n"
      "  <sensor type=\"perspective\"><float name=\"fov\" value=\"45\"/>\n"
      "    <transform name=\"toWorld\"><lookat origin=\"3 2 5\" target=\"0 0 0\" up=\"0 1 0\"/></transform>\n"
      "    <film type=\"hdrfilm\"><integer name=\"width\" value=\"32\"/><integer name=\"height\" value=\"32\"/></film>\n"
      "  </sensor>\n"
      "  <bsdf type=\"twosided\" id=\"w\"><bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.8\"/></bsdf></bsdf>\n"
      "  <shape type=\"obj\"><string name=\"filename\" value=\"cube.obj\"/><ref id=\"w\"/></shape>\n"
      "  <shape type=\"rectangle\"><transform name=\"toWorld\"><scale value=\"0.1\"/><rotate x=\"1\" angle=\"90\"/>"
      "<translate y=\"{}\"/></transform><emitter type=\"area\"><rgb name=\"radiance\" value=\"50\"/></emitter></shape>\n"
      "  <shape type=\"rectangle\"><transform name=\"toWorld\"><scale value=\"6\"/><rotate x=\"1\" angle=\"-90\"/>"
      "<translate y=\"{}\"/></transform><ref id=\"w\"/></shape>\n"
      "</scene>\n",
      light_y, floor_y);
  Scene s = load_scene((dir / "scene.xml").string());
  fs::remove_all(dir);
  s.build();
  return s;
}

size_t lit_pixels(const Image& img) {
  size_t n = 0;
  for (const RGB& c : img.pixels) n += c.luminance() > 1e-5f;
  return n;
}

Image render(const Scene& s, const std::string& method, ParamSet p, int spp) {
  std::unique_ptr<Integrator> integ = create_integrator(method, p);
  RenderOptions opt;
  opt.seed = 5;
  opt.spp = integ->total_spp(spp, true);
  RenderStats stats;
  return render_scene(s, *integ, opt, stats).image;
}

TEST(LightLeaks, ThePathTracerSeesNothingOfALightInAClosedSmoothCube) {
  set_thread_count(2);
  for (float floor_y : {-1.2f, -1.001f}) {
    const Scene s = closed_cube(floor_y);
    EXPECT_EQ(lit_pixels(render(s, "path", ParamSet{}, 16)), 0u) << "floor at " << floor_y;
  }
}

TEST(LightLeaks, NoManyLightPresetKernelOrCompensationLightsOutsideAClosedCube) {
  set_thread_count(2);
  struct Case {
    const char* method;
    std::vector<std::pair<const char*, const char*>> params;
  };
  const std::vector<Case> cases = {
      {"ir", {}},
      {"ir", {{"direct", "vpl"}}},
      {"lightcuts", {}},
      {"lightcuts", {{"reconstruction", "4"}}},
      {"stochastic-lightcuts", {}},
      {"mdlc", {{"spp", "2"}}},
      {"mrcs", {}},
      {"lightslice", {{"slices", "16"}}},
      {"importance-caching", {}},
      {"ir", {{"kernel", "vsl"}}},                // a test per kernel: virtual spherical lights
      {"lightcuts", {{"kernel", "vsl"}}},
      {"ir", {{"clamp", "5"}, {"compensation", "path"}}},
      {"ir", {{"clamp", "5"}, {"compensation", "screen-space"}}},
      {"ir", {{"clamp", "5"}, {"compensation", "local"}}},
  };
  for (float floor_y : {-1.2f, -1.001f}) {
    const Scene s = closed_cube(floor_y);
    for (const Case& c : cases) {
      ParamSet p;
      p.set("vpls", "2000", "test");
      std::string what = fmt::format("{} (floor at {})", c.method, floor_y);
      for (const auto& [k, v] : c.params) {
        p.set(k, v, "test");
        what += fmt::format(" {}={}", k, v);
      }
      EXPECT_EQ(lit_pixels(render(s, c.method, p, 1)), 0u) << what;
    }
  }
}

TEST(LightLeaks, AnOpenCubeStillLetsLightOut) {
  // The same scene with the light above the cube: the test above is not passing for want of
  // light (every method lights the floor and the cube's outside).
  set_thread_count(2);
  const Scene s = closed_cube(-1.2f, 2.5f);
  EXPECT_GT(lit_pixels(render(s, "path", ParamSet{}, 4)), 200u);
  for (const char* method : {"ir", "lightcuts"}) {
    ParamSet p;
    p.set("vpls", "500", "test");
    EXPECT_GT(lit_pixels(render(s, method, p, 1)), 200u) << method;
  }
  ParamSet vsl;
  vsl.set("vpls", "500", "test");
  vsl.set("kernel", "vsl", "test");
  EXPECT_GT(lit_pixels(render(s, "ir", vsl, 1)), 200u);
}

}  // namespace
}  // namespace ml
