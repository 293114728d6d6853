// Every method preset renders bit-identical images to those recorded before the stage
// pipeline replaced the hand-wired instant-radiosity integrator (issue 15): a checksum of the
// film's float bits per (scene, method, parameters, seed). A change that alters a preset's
// image on purpose (a new default) updates the table in its own commit, saying why.
//
// MANYLIGHT_PRINT_CHECKSUMS=1 prints the table as C++ rows instead of checking it.
// The checksums depend on Embree's hit points, so on a CPU with another vector ISA they may
// differ by an ulp somewhere; the failure message then names every differing row.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/parallel.h"
#include "io/loaders.h"
#include "render/integrator.h"
#include "render/render_loop.h"

namespace ml {
namespace {

struct PresetCase {
  const char* scene;  // "builtin" or a path below ../shared/scenes
  const char* method;
  std::vector<std::pair<const char*, const char*>> params;
  uint64_t checksum;
};

uint64_t image_checksum(const Image& img) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a over the float bits
  for (const RGB& c : img.pixels)
    for (float f : {c.r, c.g, c.b}) {
      uint32_t u;
      std::memcpy(&u, &f, 4);
      for (int k = 0; k < 4; ++k) {
        h ^= (u >> (8 * k)) & 0xffu;
        h *= 1099511628211ull;
      }
    }
  return h;
}

Scene preset_scene(const std::string& name) {
  Scene s = name == "builtin" ? builtin_cornell_box()
                              : load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/scenes/" + name);
  s.film.width = 20;
  s.film.height = 20;
  s.build();
  return s;
}

const std::vector<PresetCase>& preset_cases() {
  static const std::vector<PresetCase> cases = {
#include "data/preset_checksums.inc"
  };
  return cases;
}

TEST(PresetChecksums, EveryPresetRendersTheRecordedImage) {
  const bool print = std::getenv("MANYLIGHT_PRINT_CHECKSUMS") != nullptr;
  set_thread_count(2);
  std::string last_scene;
  Scene scene;
  std::vector<std::string> failures;
  for (const PresetCase& c : preset_cases()) {
    if (c.scene != last_scene) {
      scene = preset_scene(c.scene);
      last_scene = c.scene;
    }
    ParamSet params;
    std::string desc;
    for (const auto& [k, v] : c.params) {
      params.set(k, v, "test");
      desc += fmt::format(" {}={}", k, v);
    }
    auto integ = create_integrator(c.method, params);
    RenderOptions opt;
    opt.seed = 7;
    opt.spp = integ->total_spp(2, true);
    RenderStats stats;
    RenderOutput out = render_scene(scene, *integ, opt, stats);
    const uint64_t h = image_checksum(out.image);
    std::string params_src;
    for (const auto& [k, v] : c.params) params_src += fmt::format("{{\"{}\", \"{}\"}}, ", k, v);
    if (print) {
      fmt::print("{{\"{}\", \"{}\", {{{}}}, 0x{:016x}ull}},\n", c.scene, c.method, params_src, h);
    } else if (h != c.checksum) {
      failures.push_back(fmt::format("{} {}{}: 0x{:016x}, recorded 0x{:016x}", c.scene, c.method, desc, h, c.checksum));
    }
  }
  for (const auto& f : failures) ADD_FAILURE() << f;
}

}  // namespace
}  // namespace ml
