// Region masks (render/regions.h) and region-wise comparison, for the singularity tables (§5).
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/image.h"
#include "io/loaders.h"
#include "render/regions.h"
#include "scene/bsdfs.h"
#include "scene/texture.h"

using namespace ml;

TEST(ImageCompare, MaskedComparisonUsesOnlyTheSelectedPixels) {
  Image ref(4, 1), img(4, 1), mask(4, 1);
  for (int x = 0; x < 4; ++x) ref.at(x, 0) = RGB(1.f);
  img = ref;
  img.at(3, 0) = RGB(2.f);        // the only wrong pixel
  mask.at(3, 0) = RGB(0, 1, 0);   // selected in channel 1 only
  mask.at(0, 0) = RGB(1, 1, 0);
  ImageErrors g = compare_images_masked(img, ref, mask, 1);
  EXPECT_EQ(g.pixels, 2u);
  EXPECT_NEAR(g.rel_mse, 0.5 * 1.0 / 1.01, 1e-9);  // (2-1)^2 / (1 + 0.01) over 2 pixels
  ImageErrors r = compare_images_masked(img, ref, mask, 0);
  EXPECT_EQ(r.pixels, 1u);
  EXPECT_EQ(r.rel_mse, 0.0);
  ImageErrors none = compare_images_masked(img, ref, mask, 2);
  EXPECT_EQ(none.pixels, 0u);
  EXPECT_EQ(none.rel_mse, 0.0);
  EXPECT_THROW(compare_images_masked(img, ref, Image(3, 1), 0), Error);
  EXPECT_THROW(compare_images_masked(img, ref, mask, 3), Error);
  EXPECT_NEAR(compare_images(img, ref).rel_mse, 0.25 / 1.01, 1e-9);
}

TEST(Regions, CornerPixelsLieAlongTheEdgesOfTheCornellBox) {
  Scene s = load_scene(std::string(MANYLIGHT_SHARED_DIR) + "/references/cornell-box/scene.xml");
  s.film.width = s.film.height = 64;
  // A glossy left wall, so that the glossy mask has something to find.
  int glossy = int(s.bsdfs.size());
  s.bsdfs.push_back(make_phong(constant_texture(RGB(0.4f)), constant_texture(RGB(0.3f)), 30.f));
  for (TriangleMesh& m : s.meshes)
    if (m.name.find("leftwall") != std::string::npos) m.bsdf = glossy;
  s.build();
  Image masks = classify_regions(s, RegionOptions{});
  size_t corner = 0, glossy_px = 0, covered = 0, centre_corner = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const RGB& p = masks.at(x, y);
      corner += p.r > 0.5f;
      glossy_px += p.g > 0.5f;
      covered += p.b > 0.5f;
      // The middle of the back wall is far from every edge.
      if (x > 28 && x < 36 && y > 8 && y < 16) centre_corner += p.r > 0.5f;
    }
  EXPECT_EQ(covered, 64u * 64u);  // the box fills the frame
  EXPECT_GT(corner, 64u * 64u / 50);
  EXPECT_LT(corner, 64u * 64u / 2);
  EXPECT_EQ(centre_corner, 0u);
  EXPECT_GT(glossy_px, 64u * 64u / 20);  // the left wall
  EXPECT_LT(glossy_px, 64u * 64u / 3);
  // The edge between the back wall and the floor, bottom centre, is a corner.
  size_t bottom_edge = 0;
  for (int x = 24; x < 40; ++x)
    for (int y = 40; y < 64; ++y) bottom_edge += masks.at(x, y).r > 0.5f;
  EXPECT_GT(bottom_edge, 0u);
  RegionOptions bad;
  bad.corner_radius = 0.f;
  EXPECT_THROW(classify_regions(s, bad), Error);
}
