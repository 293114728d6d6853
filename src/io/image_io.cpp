// Image reading and writing (core/image.h): OpenEXR through the OpenEXR 3 C++ API, PFM by hand
// (the format is three header lines and raw floats), PNG/JPEG/TGA/HDR through stb_image and PNG
// output through stb_image_write. This file owns the one stb implementation in the program.
//
// Every write goes to a temporary file beside the target and is renamed over it, so a crash or
// a full disk never leaves a truncated image under the final name. Every read checks the
// dimensions against kMaxPixels before it allocates, so a corrupt or hostile header cannot ask
// for terabytes.
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_WRITE_IMPLEMENTATION
// Only the formats read_image promises: fewer decoders means garbage is less likely to be
// mistaken for some exotic format (stb tries every enabled decoder in turn).
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STBI_ONLY_HDR
#define STBI_ONLY_TGA
#define STBI_FAILURE_USERMSG
// Zeroed allocations: stb's JPEG decoder reads the Huffman tables of its decoder state whether or
// not the file defined them (fuzzing found an out-of-bounds read through garbage tables left in
// recycled memory; check_jpeg_huffman_tables refuses such files first, and zeroed tables make
// any other such read deterministic and in bounds: a zero table decodes every code to 0).
#define STBI_MALLOC(sz) std::calloc(1, sz)
#define STBI_REALLOC_SIZED(p, oldsz, newsz) ml_stbi_realloc_zeroed(p, oldsz, newsz)
#define STBI_FREE(p) std::free(p)
#include <cstdlib>
#include <cstring>
static void* ml_stbi_realloc_zeroed(void* p, size_t old_size, size_t new_size) {
  void* q = std::realloc(p, new_size);
  if (q && new_size > old_size) std::memset(static_cast<char*>(q) + old_size, 0, new_size - old_size);
  return q;
}
#include <stb_image.h>
#include <stb_image_write.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string_view>
#include <unordered_map>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image.h"
#include "io/exr_access.h"

namespace ml {
namespace {

namespace fs = std::filesystem;

static_assert(sizeof(RGB) == 3 * sizeof(float), "Image pixels are read and written as packed float triples");

// 2^28 pixels (16k x 16k) is 3 GiB of float RGB: anything larger is a corrupt header, not an image.
constexpr int64_t kMaxPixels = int64_t(1) << 28;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void check_dimensions(const std::string& path, int64_t w, int64_t h) {
  if (w <= 0 || h <= 0) fail("cannot read image '{}': invalid dimensions {} x {}", path, w, h);
  if (w > kMaxPixels || h > kMaxPixels || w * h > kMaxPixels)
    fail("cannot read image '{}': dimensions {} x {} exceed the limit of {} pixels (corrupt header?)", path, w, h,
         kMaxPixels);
}

// Existence is checked up front so that the message says "does not exist" instead of whatever
// the decoding library reports for a failed open.
void check_readable(const std::string& path) {
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) fail("cannot read image '{}': file does not exist", path);
  if (fs::is_directory(st)) fail("cannot read image '{}': it is a directory", path);
}

std::vector<unsigned char> read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read image '{}': cannot open file ({})", path, std::strerror(errno));
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  if (size < 0) fail("cannot read image '{}': cannot determine file size", path);
  in.seekg(0, std::ios::beg);
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    fail("cannot read image '{}': read error", path);
  return bytes;
}

void write_bytes(AtomicFile& out, const std::vector<unsigned char>& bytes) { out.write(bytes.data(), bytes.size()); }

// OpenEXR's output stream over the atomic file's descriptor (so that EXR output never opens
// the file by name: no symlink or race can redirect it).
class FdOStream final : public Imf::OStream {
 public:
  explicit FdOStream(AtomicFile& f) : Imf::OStream(f.temp_path().c_str()), f_(f) {}
  void write(const char c[], int n) override {
    size_t left = size_t(n);
    while (left > 0) {
      ssize_t w = ::pwrite(f_.fd(), c, left, off_t(pos_));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) fail("cannot write image '{}': write error ({})", f_.target(), std::strerror(errno));
      c += w;
      left -= size_t(w);
      pos_ += uint64_t(w);
    }
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }

 private:
  AtomicFile& f_;
  uint64_t pos_ = 0;
};

// ---------------------------------------------------------------------------------------------
// OpenEXR

// Which channels hold R, G, B: plain "R", "G", "B", or one layer's "<layer>.R/G/B" (Blender and
// Mitsuba write multi-layer files such as "ViewLayer.Combined.R"). Empty when neither exists.
struct ExrRgbNames {
  std::string r, g, b;
};
ExrRgbNames find_rgb_channels(const Imf::ChannelList& channels) {
  auto full_res_float = [&](const std::string& name) {
    const Imf::Channel* c = channels.findChannel(name);
    return c != nullptr && c->xSampling == 1 && c->ySampling == 1;
  };
  if (full_res_float("R") && full_res_float("G") && full_res_float("B")) return {"R", "G", "B"};
  for (auto it = channels.begin(); it != channels.end(); ++it) {
    std::string_view name = it.name();
    if (name.size() > 2 && name.substr(name.size() - 2) == ".R") {
      std::string prefix(name.substr(0, name.size() - 1));
      if (full_res_float(prefix + "R") && full_res_float(prefix + "G") && full_res_float(prefix + "B"))
        return {prefix + "R", prefix + "G", prefix + "B"};
    }
  }
  return {};
}

// OpenEXR allocates header attributes at sizes the file declares before reading them, so a
// 400-byte file can ask for 2 GB (fuzzing found both routes: an opaque attribute's size, and a
// preview's width x height). Walk the header(s) first as OpenEXR 3.1 reads them: fixed-size
// types by their own size, a channel list by its entries (both ignore the declared size), the
// rest by the declared size; everything must fit in the file. (Layout: magic, version, then per
// part attributes "name\0type\0" int32 size, value; a null name ends a header, and multi-part
// files end their list of headers with one more null.)
void check_exr_attribute_sizes(const std::string& path) {
  static const std::unordered_map<std::string, int> kFixedSize = {
      {"box2i", 16},   {"box2f", 16},   {"chromaticities", 32}, {"compression", 1}, {"envmap", 1},  {"float", 4},
      {"double", 8},   {"int", 4},      {"keycode", 28},        {"lineOrder", 1},   {"m33f", 36},   {"m33d", 72},
      {"m44f", 64},    {"m44d", 128},   {"rational", 8},        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
      {"v2f", 8},      {"v2d", 16},     {"v3i", 12},            {"v3f", 12},        {"v3d", 24},    {"deepImageState", 1}};
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const int64_t file_size = in.tellg();
  in.seekg(4);
  static_assert(std::endian::native == std::endian::little, "EXR headers are little-endian");
  auto truncated = [&]() { fail("cannot read image '{}': EXR header is truncated", path); };
  auto read_u32 = [&]() {
    uint32_t v = 0;
    if (!in.read(reinterpret_cast<char*>(&v), 4)) truncated();
    return v;
  };
  auto read_name = [&](std::string& out) {  // a null-terminated string of at most 255 bytes
    out.clear();
    for (char c; in.get(c);) {
      if (c == '\0') return;
      if (out.size() >= 255) fail("cannot read image '{}': EXR attribute name longer than 255 bytes", path);
      out += c;
    }
    truncated();
  };
  auto skip = [&](const std::string& name, int64_t bytes) {
    const int64_t left = file_size - int64_t(in.tellg());
    if (bytes < 0 || bytes > left)
      fail("cannot read image '{}': EXR attribute '{}' declares {} bytes, {} are left in the file (corrupt header)", path,
           name, bytes, left);
    in.seekg(bytes, std::ios::cur);
  };
  const bool multipart = (read_u32() & 0x1000u) != 0;
  std::string name, type, channel;
  for (;;) {
    read_name(name);
    if (name.empty()) {  // the end of a header
      if (!multipart) return;
      char next = 0;
      if (!in.get(next)) truncated();
      if (next == '\0') return;  // the end of the list of headers
      in.unget();
      continue;
    }
    read_name(type);
    const int64_t size = int32_t(read_u32());
    if (auto fixed = kFixedSize.find(type); fixed != kFixedSize.end()) {
      skip(name, fixed->second);
    } else if (type == "chlist") {
      for (read_name(channel); !channel.empty(); read_name(channel)) skip(name, 16);
    } else if (type == "preview") {
      const int64_t w = read_u32(), h = read_u32();
      skip(name, 4 * w * h);
    } else {
      skip(name, size);
    }
  }
}

Image read_exr(const std::string& path) {
  // OpenEXR sizes its line-offset table and tile buffers from the header while opening, before
  // we see the data window; these limits make its sanityCheck() refuse an absurd header first.
  // (Per side; the pixel count is checked below. Tiles are 32..512 pixels in practice.)
  static std::once_flag limits;
  std::call_once(limits, [] {
    Imf::Header::setMaxImageSize(1 << 20, 1 << 20);
    Imf::Header::setMaxTileSize(1 << 13, 1 << 13);
  });
  check_exr_attribute_sizes(path);
  Imf::InputFile file(path.c_str());
  const Imf::Header& header = file.header();
  const Imath::Box2i dw = header.dataWindow();
  const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
  check_dimensions(path, w, h);

  ExrRgbNames names = find_rgb_channels(header.channels());
  if (names.r.empty()) {
    // No full-resolution R, G, B: luminance ("Y") or luminance/chroma files. RgbaInputFile
    // converts those to RGB (OpenEXR's documented route), at half precision, which is what
    // such files store anyway.
    const Imf::ChannelList& ch = header.channels();
    if (!ch.findChannel("Y") && !ch.findChannel("R") && !ch.findChannel("G") && !ch.findChannel("B")) {
      std::string list;
      for (auto it = ch.begin(); it != ch.end(); ++it) list += std::string(list.empty() ? "" : ", ") + it.name();
      fail("cannot read image '{}': no R, G, B or Y channels (channels: {})", path, list.empty() ? "none" : list);
    }
    Imf::RgbaInputFile rgba(path.c_str());
    std::vector<Imf::Rgba> buf(size_t(w) * size_t(h));
    rgba.setFrameBuffer(buf.data() - dw.min.x - dw.min.y * w, 1, size_t(w));
    rgba.readPixels(dw.min.y, dw.max.y);
    Image img(static_cast<int>(w), static_cast<int>(h));
    for (size_t i = 0; i < buf.size(); ++i) img.pixels[i] = RGB(float(buf[i].r), float(buf[i].g), float(buf[i].b));
    return img;
  }

  Image img(static_cast<int>(w), static_cast<int>(h));
  const size_t xs = sizeof(RGB), ys = sizeof(RGB) * size_t(w);
  Imf::FrameBuffer fb;
  // Slice::Make offsets the base pointer by the data window's origin without the out-of-range
  // pointer arithmetic the classic "base - min.x" idiom needs. OpenEXR converts half to float.
  fb.insert(names.r, Imf::Slice::Make(Imf::FLOAT, &img.pixels[0].r, dw, xs, ys));
  fb.insert(names.g, Imf::Slice::Make(Imf::FLOAT, &img.pixels[0].g, dw, xs, ys));
  fb.insert(names.b, Imf::Slice::Make(Imf::FLOAT, &img.pixels[0].b, dw, xs, ys));
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return img;
}

void write_exr(AtomicFile& file, const Image& img) {
  Imf::Header header(img.width, img.height);
  header.compression() = Imf::ZIP_COMPRESSION;  // lossless, what Mitsuba and Blender default to
  for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
  FdOStream stream(file);
  Imf::OutputFile out(stream, header);  // flushed by its destructor below
  const size_t xs = sizeof(RGB), ys = sizeof(RGB) * size_t(img.width);
  const Imath::V2i origin(0, 0);
  Imf::FrameBuffer fb;
  fb.insert("R", Imf::Slice::Make(Imf::FLOAT, &img.pixels[0].r, origin, img.width, img.height, xs, ys));
  fb.insert("G", Imf::Slice::Make(Imf::FLOAT, &img.pixels[0].g, origin, img.width, img.height, xs, ys));
  fb.insert("B", Imf::Slice::Make(Imf::FLOAT, &img.pixels[0].b, origin, img.width, img.height, xs, ys));
  out.setFrameBuffer(fb);
  out.writePixels(img.height);
}

// ---------------------------------------------------------------------------------------------
// PFM: "PF" (RGB) or "Pf" (grey), width, height, scale (negative = little-endian), each separated
// by white space, then exactly one white-space byte and the raw floats, rows bottom to top.

Image read_pfm(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  size_t pos = 0;
  auto skip_space = [&] {
    while (pos < bytes.size() && std::isspace(bytes[pos])) ++pos;
  };
  auto token = [&](const char* what) {
    skip_space();
    size_t start = pos;
    while (pos < bytes.size() && !std::isspace(bytes[pos]) && pos - start < 64) ++pos;
    if (pos == start) fail("cannot read image '{}': PFM header ends before the {}", path, what);
    return std::string(bytes.begin() + std::ptrdiff_t(start), bytes.begin() + std::ptrdiff_t(pos));
  };
  auto integer = [&](const char* what) {
    std::string t = token(what);
    int64_t v = 0;
    for (char c : t) {
      if (c < '0' || c > '9') fail("cannot read image '{}': PFM {} '{}' is not a positive integer", path, what, t);
      v = v * 10 + (c - '0');
      if (v > kMaxPixels) break;  // enough to reject it; avoids overflow on long digit strings
    }
    return v;
  };

  const std::string magic = token("magic");
  if (magic != "PF" && magic != "Pf") fail("cannot read image '{}': not a PFM file (magic '{}')", path, magic.substr(0, 8));
  const int channels = magic == "PF" ? 3 : 1;
  const int64_t w = integer("width"), h = integer("height");
  check_dimensions(path, w, h);
  const std::string scale_text = token("scale");
  char* end = nullptr;
  const double scale = std::strtod(scale_text.c_str(), &end);
  if (end != scale_text.c_str() + scale_text.size() || !std::isfinite(scale) || scale == 0.0)
    fail("cannot read image '{}': PFM scale '{}' is not a non-zero number", path, scale_text);
  if (pos >= bytes.size() || !std::isspace(bytes[pos])) fail("cannot read image '{}': PFM header is truncated", path);
  ++pos;  // the single white-space byte that ends the header

  const size_t count = size_t(w) * size_t(h) * size_t(channels);
  if (bytes.size() - pos < count * sizeof(float))
    fail("cannot read image '{}': truncated PFM data ({} bytes for {} x {} x {} floats, need {})", path,
         bytes.size() - pos, w, h, channels, count * sizeof(float));

  const bool file_little = scale < 0;
  const bool swap = file_little != (std::endian::native == std::endian::little);
  // pbrt-v3 (ReadImagePFM) multiplies by |scale| when it is not 1; so do we.
  const float mult = float(std::abs(scale));
  Image img(static_cast<int>(w), static_cast<int>(h));
  const unsigned char* data = bytes.data() + pos;
  for (int64_t row = 0; row < h; ++row) {
    const int y = int(h - 1 - row);  // the first stored row is the bottom of the image
    for (int x = 0; x < int(w); ++x) {
      float v[3];
      for (int c = 0; c < channels; ++c) {
        uint32_t u;
        std::memcpy(&u, data + ((size_t(row) * size_t(w) + size_t(x)) * size_t(channels) + size_t(c)) * 4, 4);
        if (swap) u = __builtin_bswap32(u);
        std::memcpy(&v[c], &u, 4);
        if (mult != 1.f) v[c] *= mult;
      }
      img.at(x, y) = channels == 3 ? RGB(v[0], v[1], v[2]) : RGB(v[0]);
    }
  }
  return img;
}

std::vector<unsigned char> encode_pfm(const Image& img) {
  // Native byte order, announced by the sign of the scale (-1 little-endian, 1 big-endian).
  const char* scale = std::endian::native == std::endian::little ? "-1" : "1";
  const std::string header = fmt::format("PF\n{} {}\n{}\n", img.width, img.height, scale);
  std::vector<unsigned char> out(header.begin(), header.end());
  const size_t row_bytes = size_t(img.width) * sizeof(RGB);
  out.resize(header.size() + row_bytes * size_t(img.height));
  for (int row = 0; row < img.height; ++row)
    std::memcpy(out.data() + header.size() + size_t(row) * row_bytes, &img.at(0, img.height - 1 - row), row_bytes);
  return out;
}

// ---------------------------------------------------------------------------------------------
// stb_image formats

enum class StbKind { Png, Jpeg, Hdr, Tga, Unknown };

// By content, not by extension: scene collections often ship a PNG named .jpg. TGA has no
// signature, so it is only tried for files named .tga (stb's TGA test accepts many random bytes).
StbKind sniff(const std::vector<unsigned char>& b, const std::string& ext) {
  static const unsigned char png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() >= 8 && std::memcmp(b.data(), png_sig, 8) == 0) return StbKind::Png;
  if (b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff) return StbKind::Jpeg;
  auto starts = [&](const char* s) { return b.size() >= std::strlen(s) && std::memcmp(b.data(), s, std::strlen(s)) == 0; };
  if (starts("#?RADIANCE\n") || starts("#?RGBE\n")) return StbKind::Hdr;
  if (ext == ".tga") return StbKind::Tga;
  return StbKind::Unknown;
}

// stb grows its PNG data buffer to each chunk's declared length before reading it (up to 4 GB
// from a tiny file; fuzzing found it), so the chunk lengths are checked against the file first.
void check_png_chunk_lengths(const std::string& path, const std::vector<unsigned char>& b) {
  for (size_t at = 8; at + 8 <= b.size();) {
    const uint64_t length = (uint64_t(b[at]) << 24) | (uint64_t(b[at + 1]) << 16) | (uint64_t(b[at + 2]) << 8) | b[at + 3];
    const std::string_view type(reinterpret_cast<const char*>(&b[at + 4]), 4);
    const size_t left = b.size() - at - 8;  // after the length and type fields
    if (length + 4 > left)                   // data, then its CRC
      fail("cannot read image '{}': PNG chunk '{}' at byte {} declares {} bytes, {} are left in the file (corrupt file)",
           path, type, at, length, left);
    if (type == "IEND") return;
    at += length + 12;  // length, type, data, CRC
  }
}

// stb reads past the end of a TGA as zeros, so a truncated or garbage .tga "decodes" to a black
// image as large as its header says (fuzzing found 800 MB from 60 bytes). The pixel data must be
// in the file: all of it when uncompressed, one packet per 128 pixels at least when RLE.
void check_tga_size(const std::string& path, const std::vector<unsigned char>& b) {
  if (b.size() < 18) fail("cannot read image '{}': TGA header is truncated", path);
  auto u16 = [&](size_t at) { return uint64_t(b[at]) | (uint64_t(b[at + 1]) << 8); };
  const uint64_t type = b[2], palette = u16(5) * ((uint64_t(b[7]) + 7) / 8);
  const uint64_t pixels = u16(12) * u16(14), pixel_bytes = std::max<uint64_t>(1, (uint64_t(b[16]) + 7) / 8);
  const uint64_t data = 18 + b[0] + palette;
  const uint64_t needed = data + (type >= 9 ? (pixels + 127) / 128 * (1 + pixel_bytes) : pixels * pixel_bytes);
  if (needed > b.size())
    fail("cannot read image '{}': TGA of {} x {} pixels needs at least {} bytes, the file has {} (truncated or not a TGA)",
         path, u16(12), u16(14), needed, b.size());
}

// A JPEG scan may name Huffman tables the file never defined, and stb then decodes with
// whatever its tables hold (fuzzing found an out-of-bounds read that way). Every scan's tables
// must have been defined by an earlier DHT segment: DC and AC for sequential JPEGs; in
// progressive ones a DC scan needs only DC tables (none when refining) and an AC scan only AC.
void check_jpeg_huffman_tables(const std::string& path, const std::vector<unsigned char>& b) {
  bool defined[2][4] = {};
  bool progressive = false;
  for (size_t at = 2; at + 4 <= b.size();) {
    if (b[at] != 0xff) {  // entropy-coded data after a scan: skip to the next marker
      ++at;
      continue;
    }
    const unsigned char m = b[at + 1];
    if (m == 0xff) {
      ++at;  // fill byte
      continue;
    }
    if (m == 0x00 || m == 0x01 || (m >= 0xd0 && m <= 0xd7)) {  // stuffed byte, TEM, restart
      at += 2;
      continue;
    }
    if (m == 0xd9) return;  // end of image
    const size_t length = (size_t(b[at + 2]) << 8) | b[at + 3];
    if (length < 2 || at + 2 + length > b.size()) return;  // truncated: stb reports it
    const unsigned char* seg = &b[at + 4];
    const size_t n = length - 2;
    if (m == 0xc2 || m == 0xc6 || m == 0xca || m == 0xce) progressive = true;
    if (m == 0xc4) {  // DHT: tables of class (0 DC, 1 AC) and id, each with 16 counts
      for (size_t j = 0; j + 17 <= n;) {
        const int tc = seg[j] >> 4, th = seg[j] & 15;
        size_t count = 0;
        for (int k = 1; k <= 16; ++k) count += seg[j + size_t(k)];
        if (tc <= 1 && th <= 3) defined[tc][th] = true;
        j += 17 + count;
      }
    } else if (m == 0xda && n >= 1) {  // SOS: components, then Ss, Se, Ah/Al
      const size_t components = seg[0];
      if (n < 1 + 2 * components + 3) return;
      const unsigned char ss = seg[1 + 2 * components], ah = seg[3 + 2 * components] >> 4;
      const bool need_dc = !progressive || (ss == 0 && ah == 0), need_ac = !progressive || ss > 0;
      for (size_t c = 0; c < components; ++c) {
        const int td = seg[2 + 2 * c] >> 4, ta = seg[2 + 2 * c] & 15;
        if ((need_dc && (td > 3 || !defined[0][td])) || (need_ac && (ta > 3 || !defined[1][ta])))
          fail("cannot read image '{}': a JPEG scan uses a Huffman table the file does not define (corrupt file)",
               path);
      }
    }
    at += 2 + length;
  }
}

Image read_stb(const std::string& path, const std::string& ext, bool srgb_8bit) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  if (bytes.size() > size_t(INT_MAX)) fail("cannot read image '{}': file too large", path);
  const StbKind kind = sniff(bytes, ext);
  if (kind == StbKind::Unknown)
    fail("cannot read image '{}': not a PNG, JPEG or Radiance HDR file (unrecognised signature)", path);
  if (kind == StbKind::Png) check_png_chunk_lengths(path, bytes);
  if (kind == StbKind::Tga) check_tga_size(path, bytes);
  if (kind == StbKind::Jpeg) check_jpeg_huffman_tables(path, bytes);
  const auto* data = bytes.data();
  const int len = int(bytes.size());

  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(data, len, &w, &h, &comp))
    fail("cannot read image '{}': {}", path, stbi_failure_reason());
  check_dimensions(path, w, h);

  // The image is allocated after stb decoded the file, not from the header: a 300-byte PNG can
  // claim 60 million pixels, and stb's decoder fails on the missing data before it allocates.
  const size_t n = size_t(w) * size_t(h);
  if (kind == StbKind::Hdr) {
    // Radiance HDR stores linear radiance: no transfer function.
    float* px = stbi_loadf_from_memory(data, len, &w, &h, &comp, 3);
    if (!px) fail("cannot read image '{}': {}", path, stbi_failure_reason());
    Image img(w, h);
    for (size_t i = 0; i < n; ++i) img.pixels[i] = RGB(px[3 * i], px[3 * i + 1], px[3 * i + 2]);
    stbi_image_free(px);
    return img;
  }
  // 8- and 16-bit colour is display-referred sRGB; decoding it to linear when asked is Mitsuba's
  // default for colour bitmaps (raw = false). Grey is expanded to RGB and alpha dropped by stb.
  auto decode = [&](float v) { return srgb_8bit ? srgb_to_linear(v) : v; };
  if (stbi_is_16_bit_from_memory(data, len)) {
    stbi_us* px = stbi_load_16_from_memory(data, len, &w, &h, &comp, 3);
    if (!px) fail("cannot read image '{}': {}", path, stbi_failure_reason());
    Image img(w, h);
    for (size_t i = 0; i < n; ++i)
      img.pixels[i] = RGB(decode(px[3 * i] / 65535.f), decode(px[3 * i + 1] / 65535.f), decode(px[3 * i + 2] / 65535.f));
    stbi_image_free(px);
    return img;
  }
  // A table, because sRGB decoding with pow() per texel is slow for large textures.
  float table[256];
  for (int i = 0; i < 256; ++i) table[i] = decode(float(i) / 255.f);
  stbi_uc* px = stbi_load_from_memory(data, len, &w, &h, &comp, 3);
  if (!px) fail("cannot read image '{}': {}", path, stbi_failure_reason());
  Image img(w, h);
  for (size_t i = 0; i < n; ++i) img.pixels[i] = RGB(table[px[3 * i]], table[px[3 * i + 1]], table[px[3 * i + 2]]);
  stbi_image_free(px);
  return img;
}

}  // namespace

std::vector<unsigned char> encode_png(const std::string& path, const Image& img, float exposure) {
  const float mult = std::exp2(exposure);
  std::vector<unsigned char> rgb(size_t(img.width) * size_t(img.height) * 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = img.pixels[i][c] * mult;
      // NaN would survive std::clamp; show it as black rather than as an arbitrary byte.
      v = std::isnan(v) ? 0.f : std::clamp(linear_to_srgb(std::clamp(v, 0.f, 1.f)), 0.f, 1.f);
      rgb[3 * i + size_t(c)] = static_cast<unsigned char>(v * 255.f + 0.5f);
    }
  }
  std::vector<unsigned char> out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<unsigned char>*>(ctx);
    v->insert(v->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
  };
  if (!stbi_write_png_to_func(sink, &out, img.width, img.height, 3, rgb.data(), img.width * 3))
    fail("cannot write image '{}': PNG encoding failed", path);
  return out;
}


Image read_image(const std::string& path, bool srgb_8bit) {
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && ext != ".pfm" && ext != ".png" && ext != ".jpg" && ext != ".jpeg" && ext != ".hdr" &&
      ext != ".tga")
    fail("cannot read image '{}': unknown extension '{}' (expected .exr, .pfm, .png, .jpg, .jpeg, .hdr or .tga)", path,
         ext);
  check_readable(path);
  try {
    if (ext == ".exr") return read_exr(path);
    if (ext == ".pfm") return read_pfm(path);
    return read_stb(path, ext, srgb_8bit);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // OpenEXR reports corrupt files with Iex exceptions, allocation failures with bad_alloc.
    fail("cannot read image '{}': {}", path, e.what());
  }
}

namespace {

// The output format by extension, or an error naming the file.
std::string output_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && ext != ".pfm" && ext != ".png")
    fail("cannot write image '{}': unknown extension '{}' (expected .exr, .pfm or .png)", path, ext);
  return ext;
}

}  // namespace

void check_image_output(const std::string& path) {
  output_extension(path);
  AtomicFile::check_writable(path, "output image");
}

void write_image_to(AtomicFile& file, const Image& img, float exposure) {
  const std::string& path = file.target();
  const std::string ext = output_extension(path);
  if (img.width <= 0 || img.height <= 0) fail("cannot write image '{}': empty image ({} x {})", path, img.width, img.height);
  if (img.pixels.size() != size_t(img.width) * size_t(img.height))
    fail("cannot write image '{}': {} pixels for a {} x {} image", path, img.pixels.size(), img.width, img.height);
  try {
    if (ext == ".exr")
      write_exr(file, img);
    else if (ext == ".pfm")
      write_bytes(file, encode_pfm(img));
    else
      write_bytes(file, encode_png(path, img, exposure));
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail("cannot write image '{}': {}", path, e.what());
  }
}

void write_image(const std::string& path, const Image& img, float exposure) {
  check_image_output(path);
  AtomicFile file(path);
  write_image_to(file, img, exposure);
  file.commit();
}

void check_exr_before_open(const std::string& path) {
  static std::once_flag limits;
  std::call_once(limits, [] {
    Imf::Header::setMaxImageSize(1 << 20, 1 << 20);
    Imf::Header::setMaxTileSize(1 << 13, 1 << 13);
  });
  check_exr_attribute_sizes(path);
}

std::unique_ptr<Imf::OStream> exr_output_stream(AtomicFile& file) { return std::make_unique<FdOStream>(file); }

}  // namespace ml
