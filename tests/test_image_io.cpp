// Image I/O (EXR, PFM, PNG, stb formats), image comparison, and bitmap/checkerboard textures.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <gtest/gtest.h>
#include <stb/stb_image_write.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "scene/texture.h"

using namespace ml;
namespace fs = std::filesystem;

namespace {

// A fresh directory per test, removed afterwards.
class ImageDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("manylight-image-") + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    return names;
  }
  fs::path dir_;
};

void write_raw(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

std::string float_bytes(std::vector<float> v, bool big_endian) {
  std::string s(v.size() * 4, '\0');
  for (size_t i = 0; i < v.size(); ++i) {
    uint32_t u;
    std::memcpy(&u, &v[i], 4);
    for (int b = 0; b < 4; ++b) s[4 * i + size_t(b)] = char(big_endian ? (u >> (24 - 8 * b)) & 0xff : (u >> (8 * b)) & 0xff);
  }
  return s;
}

// Expects f to throw ml::Error whose message contains `needle` (the file name).
void expect_error_naming(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no ml::Error thrown; expected one naming " << needle;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-ml::Error exception: " << e.what();
  }
}

Image test_pattern(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y) = RGB(0.1f * x + 0.013f, 0.7f * y + 1e-4f, float(x * 31 + y * 7) * 3.5f);
  return img;
}

void expect_same_pixels(const Image& a, const Image& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  for (size_t i = 0; i < a.pixels.size(); ++i) ASSERT_EQ(a.pixels[i], b.pixels[i]) << "pixel " << i;
}

}  // namespace

// --------------------------------------------------------------------------------------------
// Round trips

using ImageIo = ImageDir;

TEST_F(ImageIo, ExrRoundTripIsExactFloat32) {
  Image img = test_pattern(7, 5);
  img.at(3, 2) = RGB(-2.5f, 1e-20f, 6.5e4f * 3);  // values half precision would lose
  write_image(file("a.exr"), img);
  expect_same_pixels(read_image(file("a.exr")), img);
}

TEST_F(ImageIo, ReadsHalfRgbaLuminanceAndLayeredExr) {
  // Half RGBA with a data window that does not start at (0, 0); alpha is ignored.
  {
    const Imath::Box2i dw(Imath::V2i(10, 20), Imath::V2i(12, 21));  // 3 x 2
    Imf::Header h(Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(63, 63)), dw);
    Imf::RgbaOutputFile out(file("rgba.exr").c_str(), h, Imf::WRITE_RGBA);
    std::vector<Imf::Rgba> px(6);
    for (int i = 0; i < 6; ++i) px[size_t(i)] = Imf::Rgba(half(0.5f * i), half(2.f), half(-1.f * i), half(0.25f));
    out.setFrameBuffer(px.data() - 10 - 20 * 3, 1, 3);
    out.writePixels(2);
  }
  Image rgba = read_image(file("rgba.exr"));
  ASSERT_EQ(rgba.width, 3);
  ASSERT_EQ(rgba.height, 2);
  EXPECT_EQ(rgba.at(2, 1), RGB(2.5f, 2.f, -5.f));  // pixel 5: row 1, column 2
  // Luminance only: grey RGB.
  {
    Imf::RgbaOutputFile out(file("y.exr").c_str(), 2, 1, Imf::WRITE_Y);
    std::vector<Imf::Rgba> px = {Imf::Rgba(half(0.75f), half(0.75f), half(0.75f)), Imf::Rgba(half(3.f), half(3.f), half(3.f))};
    out.setFrameBuffer(px.data(), 1, 2);
    out.writePixels(1);
  }
  Image y = read_image(file("y.exr"));
  EXPECT_NEAR(y.at(0, 0).r, 0.75f, 1e-3f);
  EXPECT_NEAR(y.at(1, 0).b, 3.f, 3e-3f);
  // Multi-layer names as Blender writes them ("<layer>.<pass>.R").
  {
    Imf::Header h(2, 1);
    for (const char* c : {"View.Combined.R", "View.Combined.G", "View.Combined.B", "View.Depth.Z"})
      h.channels().insert(c, Imf::Channel(Imf::FLOAT));
    Imf::OutputFile out(file("layer.exr").c_str(), h);
    float r[2] = {1, 2}, g[2] = {3, 4}, b[2] = {5, 6}, z[2] = {9, 9};
    Imf::FrameBuffer fb;
    fb.insert("View.Combined.R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r), 4, 8));
    fb.insert("View.Combined.G", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(g), 4, 8));
    fb.insert("View.Combined.B", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(b), 4, 8));
    fb.insert("View.Depth.Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z), 4, 8));
    out.setFrameBuffer(fb);
    out.writePixels(1);
  }
  Image layer = read_image(file("layer.exr"));
  EXPECT_EQ(layer.at(1, 0), RGB(2, 4, 6));
  // Depth only: no colour channels, an error that names the file.
  {
    Imf::Header h(1, 1);
    h.channels().insert("Z", Imf::Channel(Imf::FLOAT));
    Imf::OutputFile out(file("depth.exr").c_str(), h);
    float z = 1;
    Imf::FrameBuffer fb;
    fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&z), 4, 4));
    out.setFrameBuffer(fb);
    out.writePixels(1);
  }
  expect_error_naming([&] { read_image(file("depth.exr")); }, "depth.exr");
}

TEST_F(ImageIo, PfmRoundTripIsExactAndStoredBottomToTop) {
  Image img = test_pattern(3, 2);
  write_image(file("a.pfm"), img);
  expect_same_pixels(read_image(file("a.pfm")), img);
  // The first stored row is the image's bottom row (y = 1 here).
  std::ifstream in(file("a.pfm"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string header = "PF\n3 2\n-1\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  float first[3];
  std::memcpy(first, bytes.data() + header.size(), sizeof(first));
  EXPECT_EQ(RGB(first[0], first[1], first[2]), img.at(0, 1));
}

TEST_F(ImageIo, PfmReadsBothEndiansGreyAndScale) {
  // Big-endian RGB, 2 x 1, scale 1.
  write_raw(file("be.pfm"), "PF\n2 1\n1.0\n" + float_bytes({1.5f, 2.f, 3.f, -4.f, 5.f, 0.25f}, true));
  Image be = read_image(file("be.pfm"));
  ASSERT_EQ(be.width, 2);
  EXPECT_EQ(be.at(0, 0), RGB(1.5f, 2.f, 3.f));
  EXPECT_EQ(be.at(1, 0), RGB(-4.f, 5.f, 0.25f));
  // Little-endian grey, 1 x 2, |scale| = 2 multiplies (pbrt's reading); rows bottom to top.
  write_raw(file("grey.pfm"), "Pf\n1 2\n-2\n" + float_bytes({1.f, 3.f}, false));
  Image grey = read_image(file("grey.pfm"));
  ASSERT_EQ(grey.height, 2);
  EXPECT_EQ(grey.at(0, 1), RGB(2.f));
  EXPECT_EQ(grey.at(0, 0), RGB(6.f));
}

TEST_F(ImageIo, PngRoundTripThroughSrgbWithin1Over255) {
  Image img(16, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 16; ++x) img.at(x, y) = RGB(x / 15.f, (x * y % 16) / 15.f, std::pow(x / 15.f, 3.f));
  write_image(file("a.png"), img);
  Image back = read_image(file("a.png"));
  ASSERT_EQ(back.width, 16);
  ASSERT_EQ(back.height, 4);
  for (size_t i = 0; i < img.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(linear_to_srgb(back.pixels[i][c]), linear_to_srgb(img.pixels[i][c]), 1.f / 255.f) << i;
  // Read raw, the bytes are the sRGB encoding.
  Image raw = read_image(file("a.png"), /*srgb_8bit=*/false);
  EXPECT_NEAR(raw.at(15, 0).r, 1.f, 1e-6f);
  EXPECT_NEAR(raw.at(5, 0).r, linear_to_srgb(5 / 15.f), 0.5f / 255.f + 1e-6f);
}

TEST_F(ImageIo, PngExposureClipsAndNanIsBlack) {
  Image img(3, 1);
  img.pixels = {RGB(0.25f), RGB(5.f, -1.f, 0.5f), RGB(std::numeric_limits<float>::quiet_NaN())};
  write_image(file("e.png"), img, /*exposure=*/1.f);
  Image back = read_image(file("e.png"), false);
  EXPECT_NEAR(back.at(0, 0).r, linear_to_srgb(0.5f), 0.5f / 255.f + 1e-6f);
  EXPECT_EQ(back.at(1, 0), RGB(1.f, 0.f, 1.f));  // 5 and 2*0.5 clip to white, -1 to black
  EXPECT_EQ(back.at(2, 0), RGB(0.f));
}

TEST_F(ImageIo, ReadsSharedCornellReferenceExr) {
  const std::string path = std::string(MANYLIGHT_SHARED_DIR) + "/references/cornell-box/reference.exr";
  Image ref = read_image(path);
  ASSERT_EQ(ref.width, 256);
  ASSERT_EQ(ref.height, 256);
  RGB m = ref.mean();  // settings.md: 0.19626 0.12754 0.03610
  EXPECT_NEAR(m.r, 0.19626f, 5e-5f);
  EXPECT_NEAR(m.g, 0.12754f, 5e-5f);
  EXPECT_NEAR(m.b, 0.03610f, 5e-5f);
  float mx = 0;
  for (const RGB& p : ref.pixels) mx = std::max(mx, p.max_component());
  EXPECT_NEAR(mx, 17.f, 1e-3f);  // camera rays that hit the light read its radiance
}

TEST_F(ImageIo, ReadsHdrTgaJpegAndGreyPng) {
  // Radiance HDR is linear: RGBE keeps 8 mantissa bits, so 1% is generous.
  const float hdr[6] = {0.5f, 2.f, 10.f, 0.f, 0.125f, 1.f};
  ASSERT_TRUE(stbi_write_hdr(file("a.hdr").c_str(), 2, 1, 3, hdr));
  Image h = read_image(file("a.hdr"));
  ASSERT_EQ(h.width, 2);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(h.pixels[size_t(i / 3)][i % 3], hdr[i], 0.01f * hdr[i] + 1e-6f) << i;

  const unsigned char rgb[6] = {0, 128, 255, 64, 32, 16};
  ASSERT_TRUE(stbi_write_tga(file("a.tga").c_str(), 2, 1, 3, rgb));
  Image t = read_image(file("a.tga"));
  EXPECT_FLOAT_EQ(t.at(0, 0).g, srgb_to_linear(128 / 255.f));
  EXPECT_FLOAT_EQ(t.at(1, 0).r, srgb_to_linear(64 / 255.f));

  std::vector<unsigned char> flat(8 * 8 * 3);
  for (size_t i = 0; i < flat.size(); ++i) flat[i] = i % 3 == 0 ? 200 : (i % 3 == 1 ? 100 : 50);
  ASSERT_TRUE(stbi_write_jpg(file("a.jpg").c_str(), 8, 8, 3, flat.data(), 95));
  Image j = read_image(file("a.jpg"), false);
  EXPECT_NEAR(j.at(4, 4).r, 200 / 255.f, 4 / 255.f);  // lossy, but a flat colour survives
  EXPECT_NEAR(j.at(4, 4).b, 50 / 255.f, 4 / 255.f);

  const unsigned char grey[2] = {255, 51};
  ASSERT_TRUE(stbi_write_png(file("g.png").c_str(), 2, 1, 1, grey, 2));
  Image g = read_image(file("g.png"), false);
  EXPECT_EQ(g.at(1, 0), RGB(51 / 255.f));  // one channel expands to grey RGB
}

// Fuzzing found both: a PNG chunk length stb would allocate before reading, and a TGA whose
// missing pixels stb reads as zeros. Each is an error naming the file, not an allocation.
TEST_F(ImageIo, PngChunkLengthsAndTgaSizesAreCheckedAgainstTheFile) {
  std::vector<unsigned char> flat(16 * 16 * 3, 90);
  ASSERT_TRUE(stbi_write_png(file("ok.png").c_str(), 16, 16, 3, flat.data(), 16 * 3));
  std::ifstream in(file("ok.png"), std::ios::binary);
  std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  png[idat - 4] = '\x7f';  // the length's high byte: about 2 GB
  write_raw(file("long-chunk.png"), png);
  try {
    read_image(file("long-chunk.png"));
    ADD_FAILURE() << "a PNG chunk longer than the file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("long-chunk.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("chunk 'IDAT'"), std::string::npos) << e.what();
  }

  for (int rle : {1, 0}) {
    stbi_write_tga_with_rle = rle;
    const std::string name = rle ? "rle.tga" : "raw.tga";
    ASSERT_TRUE(stbi_write_tga(file(name).c_str(), 16, 16, 3, flat.data()));
    EXPECT_EQ(read_image(file(name)).at(3, 3), read_image(file("ok.png")).at(3, 3)) << name;
    std::ifstream t(file(name), std::ios::binary);
    std::string tga((std::istreambuf_iterator<char>(t)), std::istreambuf_iterator<char>());
    tga[13] = '\x40';  // width 16 -> 16400
    write_raw(file("wide-" + name), tga);
    expect_error_naming([&] { read_image(file("wide-" + name)); }, "wide-" + name);
  }
  stbi_write_tga_with_rle = 1;
}

// Fuzzing found it (an hour of fuzz_image): a scan naming an AC table the file never defines.
// stb decoded it with the garbage of recycled memory and read out of bounds, only sometimes;
// now it is refused from the markers, every time, naming the file.
TEST_F(ImageIo, JpegScanWithAnUndefinedHuffmanTableIsAnError) {
  const std::string crash = std::string(MANYLIGHT_TEST_DATA_DIR) + "/fuzz/jpeg-undefined-huffman-table.jpg";
  try {
    read_image(crash);
    ADD_FAILURE() << "a JPEG with an undefined Huffman table was decoded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Huffman table"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("jpeg-undefined-huffman-table.jpg"), std::string::npos) << e.what();
  }
  // Baseline and progressive JPEGs that define their tables still decode (every shared scene's
  // JPEG textures load in the scene tests).
  std::vector<unsigned char> flat(16 * 16 * 3, 120);
  ASSERT_TRUE(stbi_write_jpg(file("ok.jpg").c_str(), 16, 16, 3, flat.data(), 90));
  EXPECT_NEAR(read_image(file("ok.jpg"), false).at(5, 5).r, 120 / 255.f, 4 / 255.f);
}

TEST_F(ImageIo, Srgb8BitDecodingIsMitsubaDefault) {
  const unsigned char px[9] = {0, 0, 0, 128, 128, 128, 255, 255, 255};
  ASSERT_TRUE(stbi_write_png(file("s.png").c_str(), 3, 1, 3, px, 9));
  Image lin = read_image(file("s.png"));
  EXPECT_FLOAT_EQ(lin.at(0, 0).r, 0.f);
  EXPECT_NEAR(lin.at(1, 0).g, 0.2158605f, 1e-6f);  // sRGB 128/255 -> linear
  EXPECT_FLOAT_EQ(lin.at(2, 0).b, 1.f);
  Image raw = read_image(file("s.png"), false);
  EXPECT_FLOAT_EQ(raw.at(1, 0).g, 128 / 255.f);
}

// --------------------------------------------------------------------------------------------
// Errors

TEST_F(ImageIo, MissingAndGarbageFilesNameTheFile) {
  for (const char* name : {"missing.exr", "missing.png", "missing.pfm"})
    expect_error_naming([&] { read_image(file(name)); }, name);
  for (const char* name : {"garbage.exr", "garbage.png", "garbage.pfm", "garbage.jpg", "garbage.hdr"}) {
    write_raw(file(name), "this is not an image file at all, just some text bytes\n");
    expect_error_naming([&] { read_image(file(name)); }, name);
  }
  // A PNG signature followed by junk gets past sniffing and must fail in the decoder.
  write_raw(file("badbody.png"), std::string("\x89PNG\r\n\x1a\n", 8) + std::string(64, '\x07'));
  expect_error_naming([&] { read_image(file("badbody.png")); }, "badbody.png");
  // An EXR cut in half: valid header, missing pixel data.
  Image img = test_pattern(64, 64);
  write_image(file("whole.exr"), img);
  std::ifstream in(file("whole.exr"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write_raw(file("cut.exr"), bytes.substr(0, bytes.size() / 2));
  expect_error_naming([&] { read_image(file("cut.exr")); }, "cut.exr");
  // An EXR whose data window claims 2^30 x 2^30 pixels: refused, not allocated.
  const std::string key = std::string("dataWindow\0box2i\0\x10\0\0\0", 21);
  const size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  std::string huge = bytes;
  const int32_t big = (1 << 30) - 1;
  std::memcpy(&huge[at + key.size() + 8], &big, 4);   // max.x
  std::memcpy(&huge[at + key.size() + 12], &big, 4);  // max.y
  write_raw(file("huge.exr"), huge);
  expect_error_naming([&] { read_image(file("huge.exr")); }, "huge.exr");
  // Fuzzing found it: an attribute of a type OpenEXR does not know, declaring 800 MB in a small
  // file, which OpenEXR allocates before reading. Refused from the header walk, naming it.
  const std::string order = std::string("lineOrder\0lineOrder\0", 20);
  const size_t order_at = bytes.find(order);
  ASSERT_NE(order_at, std::string::npos);
  std::string inflated = bytes;
  inflated.replace(order_at, order.size(), std::string("lineOrdeY\0lineOrdeX\0", 20));
  const int32_t declared = 800 << 20;
  std::memcpy(&inflated[order_at + order.size()], &declared, 4);
  write_raw(file("inflated.exr"), inflated);
  try {
    read_image(file("inflated.exr"));
    ADD_FAILURE() << "an inflated EXR attribute was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("attribute 'lineOrdeY' declares 838860800 bytes"), std::string::npos) << e.what();
  }
}

TEST_F(ImageIo, BadPfmHeadersAreErrors) {
  write_raw(file("trunc.pfm"), "PF\n4 4\n-1\n" + float_bytes(std::vector<float>(4 * 4 * 3 - 1, 1.f), false));
  expect_error_naming([&] { read_image(file("trunc.pfm")); }, "trunc.pfm");
  // Claims 10^12 pixels: refused from the header, before any allocation.
  write_raw(file("huge.pfm"), "PF\n1000000 1000000\n-1\n" + float_bytes({1.f, 2.f, 3.f}, false));
  expect_error_naming([&] { read_image(file("huge.pfm")); }, "huge.pfm");
  write_raw(file("neg.pfm"), "PF\n-3 2\n-1\n");
  expect_error_naming([&] { read_image(file("neg.pfm")); }, "neg.pfm");
  write_raw(file("zero.pfm"), "PF\n0 2\n-1\n");
  expect_error_naming([&] { read_image(file("zero.pfm")); }, "zero.pfm");
  write_raw(file("scale.pfm"), "PF\n1 1\nabc\n" + float_bytes({1.f, 2.f, 3.f}, false));
  expect_error_naming([&] { read_image(file("scale.pfm")); }, "scale.pfm");
  write_raw(file("short.pfm"), "PF\n1");
  expect_error_naming([&] { read_image(file("short.pfm")); }, "short.pfm");
}

TEST_F(ImageIo, UnknownExtensionAndEmptyImageAreErrors) {
  write_raw(file("a.bmp"), "BM");
  expect_error_naming([&] { read_image(file("a.bmp")); }, "a.bmp");
  expect_error_naming([&] { write_image(file("out.tiff"), test_pattern(2, 2)); }, "out.tiff");
  expect_error_naming([&] { write_image(file("noext"), test_pattern(2, 2)); }, "noext");
  expect_error_naming([&] { write_image(file("empty.exr"), Image()); }, "empty.exr");
  expect_error_naming([&] { write_image(file("empty.png"), Image(0, 5)); }, "empty.png");
  EXPECT_EQ(listing(), std::vector<std::string>{"a.bmp"});  // the failed writes left nothing
}

TEST_F(ImageIo, WritesAreAtomic) {
  // Into a directory that does not exist: an error, and nothing created anywhere.
  const std::string nodir = file("no/such/dir/out.exr");
  for (const char* ext : {".exr", ".pfm", ".png"}) {
    const std::string p = file("nodir/out") + ext;
    expect_error_naming([&] { write_image(p, test_pattern(2, 2)); }, p);
  }
  expect_error_naming([&] { write_image(nodir, test_pattern(2, 2)); }, nodir);
  EXPECT_TRUE(listing().empty());

  // A successful write leaves exactly the target, no temporary file.
  for (const char* name : {"ok.exr", "ok.pfm", "ok.png"}) write_image(file(name), test_pattern(3, 3));
  auto names = listing();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"ok.exr", "ok.pfm", "ok.png"}));

  // Overwriting replaces the old content.
  Image other = test_pattern(5, 1);
  write_image(file("ok.exr"), other);
  expect_same_pixels(read_image(file("ok.exr")), other);

  // When the final rename fails (the target is a non-empty directory) the temporary is removed.
  fs::create_directories(dir_ / "blocked.pfm" / "inside");
  expect_error_naming([&] { write_image(file("blocked.pfm"), test_pattern(2, 2)); }, "blocked.pfm");
  names = listing();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"blocked.pfm", "ok.exr", "ok.pfm", "ok.png"}));
}

// --------------------------------------------------------------------------------------------
// Comparison

TEST(ImageCompare, KnownValues) {
  Image ref(2, 1), img(2, 1);
  ref.pixels = {RGB(0, 0, 0), RGB(1, 1, 1)};
  img.pixels = {RGB(0.5f, 0, 0), RGB(1, 2, 1)};
  ImageErrors e = compare_images(img, ref);
  // Terms (a - r)^2 / (r^2 + 0.01): 0.25 / 0.01 = 25, and 1 / 1.01; six channel values.
  EXPECT_NEAR(e.rel_mse, (25.0 + 1.0 / 1.01) / 6.0, 1e-12);
  EXPECT_NEAR(e.rmse, std::sqrt((0.25 + 1.0) / 6.0), 1e-12);
  EXPECT_NEAR(e.mae, (0.5 + 1.0) / 6.0, 1e-12);
  ImageErrors same = compare_images(ref, ref);
  EXPECT_EQ(same.rel_mse, 0.0);
  EXPECT_EQ(same.rmse, 0.0);
  EXPECT_EQ(same.mae, 0.0);
}

TEST(ImageCompare, NanCountsAsUnitErrorAndSizesMustMatch) {
  Image ref(1, 1), img(1, 1);
  ref.pixels = {RGB(0.f, 2.f, 0.f)};
  img.pixels = {RGB(std::numeric_limits<float>::quiet_NaN(), 2.f, std::numeric_limits<float>::infinity())};
  ImageErrors e = compare_images(img, ref);
  EXPECT_NEAR(e.rel_mse, 2.0 / 3.0, 1e-12);  // two non-finite values, each an error of 1
  EXPECT_TRUE(std::isfinite(e.rmse));
  EXPECT_THROW(compare_images(Image(2, 1), Image(1, 2)), Error);
  EXPECT_THROW(compare_images(Image(), Image()), Error);
  Image bad_ref(1, 1);
  bad_ref.pixels = {RGB(std::numeric_limits<float>::quiet_NaN())};
  EXPECT_THROW(compare_images(img, bad_ref), Error);
}

TEST(ImageCompare, MeanIsPerChannel) {
  Image img(2, 2);
  img.pixels = {RGB(1, 0, 4), RGB(3, 0, 4), RGB(0, 8, 4), RGB(0, 0, 4)};
  EXPECT_EQ(img.mean(), RGB(1, 2, 4));
  EXPECT_EQ(Image().mean(), RGB(0));
}

TEST(ImageCompare, ErrorImageRamp) {
  Image ref(4, 1), img(4, 1);
  for (RGB& p : ref.pixels) p = RGB(1.f);
  img.pixels = {RGB(1.f), RGB(100.f), RGB(std::numeric_limits<float>::quiet_NaN()), RGB(1.f + std::sqrt(1.01e-2f))};
  Image e = relative_error_image(img, ref);
  EXPECT_EQ(e.at(0, 0), RGB(0, 0, 1));  // no error: blue
  EXPECT_EQ(e.at(1, 0), RGB(1, 0, 0));  // error far above 1: red
  EXPECT_EQ(e.at(2, 0), RGB(1, 0, 1));  // NaN: magenta flag
  // Error 1e-2 sits at t = 0.6, between green (1/3) and yellow (2/3).
  EXPECT_NEAR(e.at(3, 0).r, 0.8f, 1e-3f);
  EXPECT_NEAR(e.at(3, 0).g, 1.f, 1e-6f);
  EXPECT_NEAR(e.at(3, 0).b, 0.f, 1e-6f);
  EXPECT_THROW(relative_error_image(Image(1, 1), Image(2, 1)), Error);
}

// --------------------------------------------------------------------------------------------
// Textures

TEST(ImageTexture, BitmapVZeroIsBottomRow) {
  // Row 0 (top) red, row 1 (bottom) blue.
  BitmapTexture t("rb", 1, 2, {RGB(1, 0, 0), RGB(0, 0, 1)}, BitmapTexture::Filter::Nearest, Transform());
  EXPECT_EQ(t.eval(Vec2(0.5f, 0.f)), RGB(0, 0, 1));
  EXPECT_EQ(t.eval(Vec2(0.5f, 0.25f)), RGB(0, 0, 1));
  EXPECT_EQ(t.eval(Vec2(0.5f, 0.75f)), RGB(1, 0, 0));
  EXPECT_EQ(t.eval(Vec2(0.5f, 0.999f)), RGB(1, 0, 0));
  // u = 0 is the left column.
  BitmapTexture lr("lr", 2, 1, {RGB(1, 0, 0), RGB(0, 1, 0)}, BitmapTexture::Filter::Nearest, Transform());
  EXPECT_EQ(lr.eval(Vec2(0.1f, 0.5f)), RGB(1, 0, 0));
  EXPECT_EQ(lr.eval(Vec2(0.9f, 0.5f)), RGB(0, 1, 0));
}

TEST(ImageTexture, BitmapWrapsWithRepeat) {
  std::vector<RGB> tex;
  for (int i = 0; i < 12; ++i) tex.push_back(RGB(float(i)));
  for (auto filter : {BitmapTexture::Filter::Nearest, BitmapTexture::Filter::Bilinear}) {
    BitmapTexture t("w", 4, 3, tex, filter, Transform());
    for (Vec2 uv : {Vec2(0.1f, 0.2f), Vec2(0.6f, 0.9f), Vec2(0.375f, 0.5f)}) {
      EXPECT_NEAR(t.eval(uv + Vec2(1, 0)).r, t.eval(uv).r, 1e-4f);
      EXPECT_NEAR(t.eval(uv + Vec2(-3, 2)).r, t.eval(uv).r, 1e-4f);
      EXPECT_NEAR(t.eval(uv + Vec2(1000, -1000)).r, t.eval(uv).r, 1e-2f);
    }
  }
  // Nearest at negative uv: u = -0.1 is the last column, v = -0.1 the top row.
  BitmapTexture n("n", 4, 3, tex, BitmapTexture::Filter::Nearest, Transform());
  EXPECT_EQ(n.eval(Vec2(-0.1f, -0.1f)), RGB(3.f));
  EXPECT_EQ(n.eval(Vec2(std::numeric_limits<float>::quiet_NaN(), 0.f)).r, n.eval(Vec2(0, 0)).r);
}

TEST(ImageTexture, BitmapBilinearMidpoints) {
  // 2 x 2: top row 0, 1; bottom row 2, 3. Texel centres at 0.25 and 0.75.
  BitmapTexture t("b", 2, 2, {RGB(0), RGB(1), RGB(2), RGB(3)}, BitmapTexture::Filter::Bilinear, Transform());
  EXPECT_FLOAT_EQ(t.eval(Vec2(0.25f, 0.25f)).r, 2.f);  // bottom-left centre exactly
  EXPECT_FLOAT_EQ(t.eval(Vec2(0.75f, 0.75f)).r, 1.f);  // top-right centre exactly
  EXPECT_FLOAT_EQ(t.eval(Vec2(0.5f, 0.25f)).r, 2.5f);  // midpoint along the bottom row
  EXPECT_FLOAT_EQ(t.eval(Vec2(0.5f, 0.5f)).r, 1.5f);   // centre: mean of all four
  EXPECT_FLOAT_EQ(t.eval(Vec2(0.f, 0.25f)).r, 2.5f);   // across the wrap: columns 1 and 0
  EXPECT_FLOAT_EQ(t.eval(Vec2(0.25f, 0.f)).r, 1.f);    // across the wrap: rows bottom and top
}

TEST(ImageTexture, BitmapToUvMeanMaxAndBadInput) {
  std::vector<RGB> tex = {RGB(0, 1, 2), RGB(4, 1, 0), RGB(2, 1, 1), RGB(2, 5, 1)};
  BitmapTexture plain("p", 2, 2, tex, BitmapTexture::Filter::Bilinear, Transform());
  BitmapTexture scaled("s", 2, 2, tex, BitmapTexture::Filter::Bilinear, Transform::scale(Vec3(2, 2, 1)));
  BitmapTexture shifted("t", 2, 2, tex, BitmapTexture::Filter::Bilinear, Transform::translate(Vec3(0.5f, 0, 0)));
  EXPECT_EQ(scaled.eval(Vec2(0.15f, 0.3f)), plain.eval(Vec2(0.3f, 0.6f)));
  EXPECT_EQ(shifted.eval(Vec2(0.1f, 0.3f)), plain.eval(Vec2(0.6f, 0.3f)));
  EXPECT_EQ(plain.mean(), RGB(2, 2, 1));
  EXPECT_EQ(plain.max_value(), RGB(4, 5, 2));
  EXPECT_NE(plain.to_string().find("'p'"), std::string::npos);
  EXPECT_NE(plain.to_string().find("bilinear"), std::string::npos);
  EXPECT_THROW(BitmapTexture("x", 2, 2, {RGB(0)}, BitmapTexture::Filter::Nearest, Transform()), Error);
  EXPECT_THROW(BitmapTexture("x", 0, 1, {}, BitmapTexture::Filter::Nearest, Transform()), Error);
  EXPECT_THROW(BitmapTexture("x", 1, 1, {RGB(std::numeric_limits<float>::quiet_NaN())}, BitmapTexture::Filter::Nearest,
                             Transform()),
               Error);
}

TEST(ImageTexture, CheckerboardMatchesMitsuba3) {
  const RGB c0(0.4f), c1(0.2f);  // Mitsuba's defaults
  CheckerboardTexture t(c0, c1, Transform());
  EXPECT_EQ(t.eval(Vec2(0.25f, 0.25f)), c0);  // both fractions below 0.5
  EXPECT_EQ(t.eval(Vec2(0.75f, 0.75f)), c0);  // both above
  EXPECT_EQ(t.eval(Vec2(0.75f, 0.25f)), c1);
  EXPECT_EQ(t.eval(Vec2(0.25f, 0.75f)), c1);
  EXPECT_EQ(t.eval(Vec2(-0.25f, 0.25f)), c1);  // frac(-0.25) = 0.75
  EXPECT_EQ(t.eval(Vec2(3.25f, -1.75f)), c0);
  CheckerboardTexture scaled(c0, c1, Transform::scale(Vec3(4, 4, 1)));
  EXPECT_EQ(scaled.eval(Vec2(0.0625f, 0.0625f)), c0);
  EXPECT_EQ(scaled.eval(Vec2(0.1875f, 0.0625f)), c1);
  EXPECT_EQ(t.mean(), RGB(0.3f));
  EXPECT_EQ(t.max_value(), c0);
  EXPECT_NE(t.to_string().find("color0"), std::string::npos);
}
