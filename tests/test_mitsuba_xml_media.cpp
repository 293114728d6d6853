// Mitsuba XML media (io/mitsuba_xml_media.cpp) in both dialects: homogeneous coefficients,
// phase functions, interior/exterior on shapes and the sensor, index-matched boundaries,
// .vol grids, and the warnings for media nested wrongly or referred to by nothing.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "io/loaders.h"
#include "mitsuba_xml_test_util.h"
#include "scene/media/grid_medium.h"

using namespace ml;
using mlxml::find_warning;
using mlxml::line_of;
using mlxml::TempDir;

namespace {

std::string scene_xml(const std::string& body, const std::string& version) {
  return "<?xml version=\"1.0\"?>\n<scene version=\"" + version + "\">\n" + body +
         "<sensor type=\"perspective\"/>\n</scene>\n";
}

const HomogeneousMedium& homogeneous(const Scene& s, int i) {
  EXPECT_GE(i, 0);
  auto* h = dynamic_cast<const HomogeneousMedium*>(s.media.at(size_t(i)).get());
  EXPECT_NE(h, nullptr);
  return *h;
}

void expect_rgb(const RGB& a, const RGB& b) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-5f) << "channel " << c;
}

}  // namespace

TEST(MitsubaXmlMedia, Dialect06IndexMatchedBoxWithSigmaAS) {
  TempDir d;
  std::string text = scene_xml(R"(
  <medium type="homogeneous" id="fog">
    <rgb name="sigmaA" value="0.1, 0.2, 0.3"/><rgb name="sigmaS" value="0.5"/>
    <float name="densityMultiplier" value="2"/>
    <phase type="hg"><float name="g" value="0.4"/></phase>
  </medium>
  <shape type="cube"><ref name="interior" id="fog"/></shape>
  <shape type="cube"><bsdf type="diffuse"/></shape>
  <sensor type="perspective"><ref id="fog"/></sensor>
)", "0.6.0");
  text.replace(text.rfind("<sensor type=\"perspective\"/>"), 29, "");
  Scene s = load_mitsuba_xml(d.write("a.xml", text));
  ASSERT_EQ(s.media.size(), 1u);
  const HomogeneousMedium& m = homogeneous(s, 0);
  expect_rgb(m.at(Vec3()).sigma_a, RGB(0.2f, 0.4f, 0.6f));
  expect_rgb(m.at(Vec3()).sigma_s, RGB(1.f));
  EXPECT_FLOAT_EQ(m.phase().g(), 0.4f);
  EXPECT_TRUE(s.meshes[0].index_matched);  // 0.6: a medium and no bsdf
  EXPECT_EQ(s.meshes[0].interior, 0);
  EXPECT_EQ(s.meshes[0].exterior, -1);
  EXPECT_FALSE(s.meshes[1].index_matched);
  EXPECT_FALSE(s.meshes[1].medium_transition);
  EXPECT_EQ(s.camera_medium, 0);
  for (const std::string& w : s.warnings.list()) ADD_FAILURE() << "unexpected warning: " << w;
  s.build();
  EXPECT_TRUE(s.has_media());
}

TEST(MitsubaXmlMedia, Dialect3SigmaTAlbedoNullBsdfAndNestedMedia) {
  TempDir d;
  std::string text = scene_xml(R"(
  <shape type="sphere">
    <bsdf type="null"/>
    <medium type="homogeneous" name="interior">
      <rgb name="sigma_t" value="1, 2, 4"/><rgb name="albedo" value="0.5, 0.25, 0"/><float name="scale" value="0.5"/>
    </medium>
  </shape>
  <shape type="cube"><bsdf type="dielectric"/>
    <medium type="homogeneous" name="interior"><float name="sigma_t" value="3"/><phase type="isotropic"/></medium>
    <medium type="homogeneous" name="exterior"/>
  </shape>
)", "3.0.0");
  Scene s = load_mitsuba_xml(d.write("b.xml", text));
  ASSERT_EQ(s.media.size(), 3u);
  const HomogeneousMedium& m = homogeneous(s, s.meshes[0].interior);
  expect_rgb(m.at(Vec3()).sigma_s, RGB(0.25f, 0.25f, 0.f));
  expect_rgb(m.at(Vec3()).sigma_a, RGB(0.25f, 0.75f, 2.f));
  EXPECT_TRUE(s.meshes[0].index_matched);
  EXPECT_FALSE(s.meshes[1].index_matched);  // glass with media on both sides
  EXPECT_TRUE(s.meshes[1].medium_transition);
  const HomogeneousMedium& glass = homogeneous(s, s.meshes[1].interior);
  expect_rgb(glass.at(Vec3()).sigma_s, RGB(2.25f));  // Mitsuba 3's default albedo 0.75
  EXPECT_TRUE(glass.phase().isotropic());
  const HomogeneousMedium& outside = homogeneous(s, s.meshes[1].exterior);
  expect_rgb(outside.at(Vec3()).sigma_t(), RGB(1.f));  // Mitsuba 3's default sigma_t 1
  for (const std::string& w : s.warnings.list()) ADD_FAILURE() << "unexpected warning: " << w;
}

TEST(MitsubaXmlMedia, HeterogeneousGridVolumeBothDialects) {
  TempDir d;
  {
    std::ofstream out(d.path("g.vol"), std::ios::binary);
    out.write("VOL\x03", 4);
    int32_t hdr[5] = {1, 2, 2, 2, 1};
    out.write(reinterpret_cast<const char*>(hdr), sizeof hdr);
    float box[6] = {-1, -1, -1, 1, 1, 1};
    out.write(reinterpret_cast<const char*>(box), sizeof box);
    for (int i = 0; i < 8; ++i) {
      float v = i < 4 ? 0.f : 2.f;  // z = 0 plane empty, z = 1 plane density 2
      out.write(reinterpret_cast<const char*>(&v), 4);
    }
  }
  Scene s06 = load_mitsuba_xml(d.write("h06.xml", scene_xml(R"(
  <medium type="heterogeneous" id="smoke">
    <volume name="density" type="gridvolume"><string name="filename" value="g.vol"/></volume>
    <volume name="albedo" type="constvolume"><spectrum name="value" value="0.8"/></volume>
    <float name="scale" value="3"/><string name="method" value="woodcock"/>
  </medium>
  <shape type="cube"><ref name="interior" id="smoke"/></shape>
)", "0.6.0")));
  ASSERT_EQ(s06.media.size(), 1u);
  auto* g = dynamic_cast<const GridMedium*>(s06.media[0].get());
  ASSERT_NE(g, nullptr);
  // 0.6: corner samples over the file's box [-1, 1]^3: z = 0 is halfway, density 1.
  EXPECT_NEAR(g->at(Vec3(0.f, 0.f, 0.f)).sigma_t().r, 3.f, 1e-5f);
  EXPECT_NEAR(g->at(Vec3(0.f, 0.f, 0.f)).sigma_s.g, 2.4f, 1e-5f);
  EXPECT_NEAR(g->at(Vec3(0.f, 0.f, 1.f)).sigma_t().r, 6.f, 1e-5f);
  EXPECT_EQ(g->at(Vec3(0.f, 0.f, 1.5f)).sigma_t().r, 0.f);
  for (const std::string& w : s06.warnings.list()) ADD_FAILURE() << "unexpected warning: " << w;
  Scene s3 = load_mitsuba_xml(d.write("h3.xml", scene_xml(R"(
  <shape type="cube"><bsdf type="null"/>
    <medium type="heterogeneous" name="interior">
      <volume name="sigma_t" type="gridvolume"><string name="filename" value="g.vol"/>
        <transform name="to_world"><translate value="-0.5, -0.5, -0.5"/></transform></volume>
      <float name="albedo" value="0.5"/>
    </medium>
  </shape>
)", "3.0.0")));
  auto* g3 = dynamic_cast<const GridMedium*>(s3.media.at(0).get());
  ASSERT_NE(g3, nullptr);
  // Mitsuba 3: the unit cube mapped by to_world, cell-centred samples: z = 0.25 is the upper plane.
  EXPECT_NEAR(g3->at(Vec3(0.f, 0.f, 0.25f)).sigma_t().r, 2.f, 1e-5f);
  EXPECT_NEAR(g3->at(Vec3(0.f, 0.f, -0.25f)).sigma_t().r, 0.f, 1e-5f);
  EXPECT_EQ(g3->at(Vec3(0.f, 0.f, 0.75f)).sigma_t().r, 0.f);
}

TEST(MitsubaXmlMedia, WrongNestingAndUnreferencedMediaAreWarnedWithTheirLine) {
  TempDir d;
  std::string text = scene_xml(R"(
  <medium type="homogeneous" id="unused"><float name="sigma_t" value="1"/></medium>
  <medium type="homogeneous" id="fog"><float name="sigma_t" value="1"/></medium>
  <shape type="cube"><ref id="fog"/></shape>
  <shape type="cube"><medium type="homogeneous" name="inside"/></shape>
  <shape type="cube"><bsdf type="diffuse"><medium type="homogeneous" name="interior"/></bsdf></shape>
)", "3.0.0");
  std::string path = d.write("w.xml", text);
  Scene s = load_mitsuba_xml(path);
  auto where = [&](const std::string& marker) { return fmt::format("{}:{}", path, line_of(text, marker)); };
  find_warning(s.warnings, {where("id=\"unused\""), "no shape (interior/exterior) and no sensor refers to this medium"});
  find_warning(s.warnings, {where("<shape type=\"cube\"><ref id=\"fog\""), "has no name: a shape's medium must be named interior or exterior"});
  find_warning(s.warnings, {where("name=\"inside\""), "is named 'inside'"});
  find_warning(s.warnings, {where("name=\"interior\"/></bsdf>"), "not supported here, ignored"});
  EXPECT_TRUE(s.media.empty()) << "a medium nobody may use was built";
  for (const TriangleMesh& m : s.meshes) EXPECT_FALSE(m.medium_transition);
}

TEST(MitsubaXmlMedia, BadMediaAreErrorsNamingTheLine) {
  TempDir d;
  auto expect_bad = [&](const std::string& body, const std::string& marker, const std::string& what) {
    std::string text = scene_xml(body, "3.0.0");
    std::string path = d.write("e.xml", text);
    mlxml::expect_error([&] { load_mitsuba_xml(path); }, {fmt::format("{}:{}:", path, line_of(text, marker)), what});
  };
  expect_bad("<shape type=\"cube\"><medium type=\"homogeneous\" name=\"interior\">\n<rgb name=\"albedo\" value=\"1.5\"/>"
             "</medium></shape>\n",
             "<rgb name=\"albedo\"", "must lie in [0, 1]");
  expect_bad("<shape type=\"cube\"><medium type=\"homogeneous\" name=\"interior\">\n<phase type=\"hg\">"
             "<float name=\"g\" value=\"1\"/></phase></medium></shape>\n",
             "<float name=\"g\"", "(-1, 1)");
  expect_bad("<shape type=\"cube\">\n<medium type=\"fancy\" name=\"interior\"/></shape>\n", "<medium type=\"fancy\"",
             "medium type 'fancy' is not supported");
  expect_bad("<shape type=\"cube\"><medium type=\"heterogeneous\" name=\"interior\">\n<volume name=\"sigma_t\" "
             "type=\"gridvolume\"><string name=\"filename\" value=\"missing.vol\"/></volume></medium></shape>\n",
             "<volume name=\"sigma_t\"", "missing.vol");
  expect_bad("<shape type=\"cube\"><medium type=\"homogeneous\" name=\"interior\">\n<float name=\"sigma_t\" "
             "value=\"-1\"/></medium></shape>\n",
             "<float name=\"sigma_t\"", "'sigma_t' must be >= 0");
}
