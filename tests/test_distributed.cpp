// Distributed rendering in one process (render/distributed_render.h, io/part_exr.h): the
// pieces the MPI and farm paths are made of. The multi-process runs are in
// tests/mpi/distributed_cli_test.sh.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image.h"
#include "core/parallel.h"
#include "io/loaders.h"
#include "io/part_exr.h"
#include "render/comm.h"
#include "render/distributed_render.h"
#include "render/pass_plan.h"
#include "render/pixel_loop.h"

using namespace ml;
namespace fs = std::filesystem;

namespace {

Scene small_box(int w, int h) {
  Scene s = builtin_cornell_box();
  s.film.width = w;
  s.film.height = h;
  s.build();
  return s;
}

RenderOptions options(Integrator& integ, int spp) {
  RenderOptions opt;
  opt.seed = 9;
  opt.spp = integ.total_spp(spp, true);
  return opt;
}

bool same_bits(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(RGB)) == 0;
}

std::string temp_path(const char* name) {
  return (fs::temp_directory_path() / fmt::format("ml_dist_{}_{}", ::getpid(), name)).string();
}

}  // namespace

TEST(Distributed, TileGridCoversBoundsExactlyOnce) {
  for (PixelBounds b : {PixelBounds{0, 40, 0, 33}, PixelBounds{5, 37, 17, 18}, PixelBounds{16, 32, 16, 32}}) {
    std::vector<int> hits(size_t(40 * 40), 0);
    const TileGrid g(b);
    for (size_t t = 0; t < g.count(); ++t) {
      const PixelBounds tile = g.tile(t);
      EXPECT_LE(tile.width(), kTileSize);
      for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) ++hits[size_t(y * 40 + x)];
    }
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) EXPECT_EQ(hits[size_t(y * 40 + x)], b.contains(x, y) ? 1 : 0) << x << "," << y;
  }
}

TEST(Distributed, BandsSplitRowsWithoutGaps) {
  const PixelBounds b{3, 20, 7, 30};
  for (int bands : {1, 2, 3, 7, 23}) {
    int next = b.y0;
    for (int g = 0; g < bands; ++g) {
      const PixelBounds r = band_of(b, g, bands);
      EXPECT_EQ(r.y0, next);
      EXPECT_EQ(r.x0, b.x0);
      EXPECT_EQ(r.x1, b.x1);
      next = r.y1;
    }
    EXPECT_EQ(next, b.y1);
  }
}

TEST(Distributed, PassPlanMatchesTheRenderLoop) {
  ParamSet p;
  auto path = create_integrator("path", p);
  RenderOptions opt = options(*path, 40);
  const std::vector<PassSlot> plan = all_passes(*path, opt);
  int spp = 0;
  for (size_t k = 0; k < plan.size(); ++k) {
    EXPECT_EQ(plan[k].pass, int(k));
    EXPECT_EQ(plan[k].first_sample, spp);
    spp += plan[k].spp;
  }
  EXPECT_EQ(spp, 40);
  const Scene s = small_box(8, 8);
  RenderStats st;
  render_scene(s, *path, opt, st);
  EXPECT_EQ(st.passes, int(plan.size()));
}

TEST(Distributed, PassDeltasInPassOrderEqualTheSingleRender) {
  set_thread_count(2);
  const Scene s = small_box(24, 20);
  ParamSet p;
  p.set("vpls", "100", "test");
  p.set("passes", "3", "test");
  auto ir = create_integrator("ir", p);
  RenderOptions opt = options(*ir, 1);
  RenderStats st;
  const Image whole = render_scene(s, *ir, opt, st).image;
  // Each pass in two bands, added in pass order, as rank 0 adds what the ranks send.
  Film film(24, 20);
  for (const PassSlot& slot : all_passes(*ir, opt))
    for (int g = 0; g < 2; ++g) {
      const PassDelta d = render_pass_delta(s, *ir, opt, slot, band_of(PixelBounds::whole(24, 20), g, 2), st, {});
      PassDelta::deserialize(d.serialize()).add_to(film);
    }
  EXPECT_TRUE(same_bits(film.image(), whole));
  EXPECT_THROW(PassDelta::deserialize("short"), Error);
}

TEST(Distributed, OneRankJobOverBoundsEqualsThoseRowsOfTheWholeImage) {
  set_thread_count(2);
  const Scene s = small_box(24, 20);
  ParamSet p;
  auto path = create_integrator("path", p);
  RenderOptions opt = options(*path, 6);
  RenderStats st;
  const Image whole = render_scene(s, *path, opt, st).image;
  JobSplit split;
  split.bounds = PixelBounds{5, 19, 3, 17};
  split.pass_end = int(all_passes(*path, opt).size());
  RenderStats js;
  const JobResult r = render_job(s, *path, opt, split, js, world());
  ASSERT_TRUE(r.root);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 24; ++x) {
      const RGB got = r.out.image.at(x, y), want = split.bounds.contains(x, y) ? whole.at(x, y) : RGB(0.f);
      ASSERT_EQ(std::memcmp(&got, &want, sizeof got), 0) << x << "," << y;
    }
  EXPECT_EQ(js.values["mpi_ranks"], 1.0);
}

TEST(Distributed, WholeImageMethodsRefusePixelBounds) {
  const Scene s = small_box(16, 16);
  ParamSet p;
  p.set("vpls", "50", "test");
  auto mrcs = create_integrator("mrcs", p);
  EXPECT_FALSE(mrcs->pixels_independent());
  ParamSet q;
  EXPECT_TRUE(create_integrator("lightcuts", q)->pixels_independent());
  RenderOptions opt = options(*mrcs, 1);
  opt.pixel_bounds = PixelBounds{0, 8, 0, 16};
  Film film(16, 16);
  RenderStats st;
  EXPECT_THROW(mrcs->render_pass(s, opt, 0, 0, 1, film, st, {}), Error);
}

TEST(Distributed, PartFilesRoundTripExactly) {
  RenderPart part;
  part.fingerprint = 0x0123456789abcdefull;
  part.method = "path";
  part.width = 9;
  part.height = 7;
  part.bounds = PixelBounds{2, 6, 1, 4};
  part.total_passes = 5;
  part.total_spp = 11;
  part.pass_begin = 0;
  part.pass_end = 2;
  for (size_t i = 0; i < part.bounds.area(); ++i)
    part.sums.push_back(Film::Pixel{0.1 * double(i) + 1e-17, 1.0 / 3.0 + double(i), 7e-300, uint32_t(i)});
  const std::string a = temp_path("a.exr"), b = temp_path("b.exr");
  {
    AtomicFile f(a);
    write_part(f, part);
    f.commit();
  }
  RenderPart back = read_part(a);
  EXPECT_EQ(back.fingerprint, part.fingerprint);
  EXPECT_EQ(back.bounds, part.bounds);
  EXPECT_EQ(back.width, 9);
  EXPECT_EQ(back.pass_end, 2);
  ASSERT_EQ(back.sums.size(), part.sums.size());
  for (size_t i = 0; i < part.sums.size(); ++i) {
    EXPECT_EQ(back.sums[i].r, part.sums[i].r);
    EXPECT_EQ(back.sums[i].g, part.sums[i].g);
    EXPECT_EQ(back.sums[i].b, part.sums[i].b);
    EXPECT_EQ(back.sums[i].n, part.sums[i].n);
  }
  // Later passes: one layer per pass.
  part.sums.clear();
  part.pass_begin = 2;
  part.pass_end = 4;
  for (int k = 2; k < 4; ++k) {
    PassDelta d;
    d.pass = k;
    d.bounds = part.bounds;
    for (size_t i = 0; i < part.bounds.area(); ++i) {
      d.rgb.insert(d.rgb.end(), {float(k) + 0.1f, float(i), 3e-30f});
      d.n.push_back(uint32_t(k + 1));
    }
    part.layers.push_back(d);
  }
  {
    AtomicFile f(b);
    write_part(f, part);
    f.commit();
  }
  back = read_part(b);
  ASSERT_EQ(back.layers.size(), 2u);
  EXPECT_EQ(back.layers[1].pass, 3);
  EXPECT_EQ(back.layers[1].rgb, part.layers[1].rgb);
  EXPECT_EQ(back.layers[1].n, part.layers[1].n);
  // An ordinary image is not a part.
  write_image(a, Image(4, 4));
  try {
    read_part(a);
    ADD_FAILURE() << "a plain EXR was read as a part";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is not a manylight part"), std::string::npos) << e.what();
  }
  fs::remove(a);
  fs::remove(b);
}
