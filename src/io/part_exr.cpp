#include "io/part_exr.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <list>

#include "core/error.h"
#include "core/params.h"
#include "io/exr_access.h"

namespace ml {

namespace {

constexpr int kMaxLayers = 1 << 14;
const char* const kRgb[3] = {"R", "G", "B"};

std::string layer_name(int pass, const char* c) { return fmt::format("pass.{:05d}.{}", pass, c); }

Imath::Box2i box_of(const PixelBounds& b) { return Imath::Box2i(Imath::V2i(b.x0, b.y0), Imath::V2i(b.x1 - 1, b.y1 - 1)); }

// Channel buffers that outlive the frame buffer that points into them.
struct Buffers {
  std::list<std::vector<float>> floats;
  std::list<std::vector<uint32_t>> uints;
  float* add_float(size_t n) { return floats.emplace_back(n, 0.f).data(); }
  uint32_t* add_uint(size_t n) { return uints.emplace_back(n, 0u).data(); }
};

void insert(Imf::FrameBuffer& fb, const std::string& name, float* p, const Imath::Box2i& dw, int w) {
  fb.insert(name, Imf::Slice::Make(Imf::FLOAT, p, dw, sizeof(float), sizeof(float) * size_t(w)));
}
void insert(Imf::FrameBuffer& fb, const std::string& name, uint32_t* p, const Imath::Box2i& dw, int w) {
  fb.insert(name, Imf::Slice::Make(Imf::UINT, p, dw, sizeof(uint32_t), sizeof(uint32_t) * size_t(w)));
}

uint64_t bits_of(double d) {
  uint64_t u;
  std::memcpy(&u, &d, 8);
  return u;
}
double double_of(uint32_t hi, uint32_t lo) {
  const uint64_t u = (uint64_t(hi) << 32) | lo;
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}
double& component(Film::Pixel& p, int c) { return c == 0 ? p.r : (c == 1 ? p.g : p.b); }

int parse_int(const std::string& path, const char* what, const std::string& s) {
  const int v = parse_non_negative_int(s);
  if (v < 0) fail("part '{}': attribute {} is '{}', not a count", path, what, s);
  return v;
}

}  // namespace

void write_part(AtomicFile& file, const RenderPart& part) {
  const PixelBounds& b = part.bounds;
  const Imath::Box2i dw = box_of(b);
  Imf::Header header(Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(part.width - 1, part.height - 1)), dw);
  header.compression() = Imf::ZIP_COMPRESSION;
  header.insert("manylight.part", Imf::StringAttribute("1"));
  header.insert("manylight.fingerprint", Imf::StringAttribute(fmt::format("{:016x}", part.fingerprint)));
  header.insert("manylight.method", Imf::StringAttribute(part.method));
  header.insert("manylight.passes", Imf::StringAttribute(fmt::format("{}:{}", part.pass_begin, part.pass_end)));
  header.insert("manylight.total_passes", Imf::StringAttribute(std::to_string(part.total_passes)));
  header.insert("manylight.total_spp", Imf::StringAttribute(std::to_string(part.total_spp)));
  const size_t n = b.area();
  Buffers buf;
  Imf::FrameBuffer fb;
  float* mean[3];
  for (int c = 0; c < 3; ++c) {
    header.channels().insert(kRgb[c], Imf::Channel(Imf::FLOAT));
    insert(fb, kRgb[c], mean[c] = buf.add_float(n), dw, b.width());
  }
  std::vector<Film::Pixel> total = part.sums;  // the preview's sums
  if (part.pass_begin == 0) {
    if (part.sums.size() != n) fail("part: {} sums for {} pixels", part.sums.size(), n);
    for (int c = 0; c < 3; ++c) {
      uint32_t* hi = buf.add_uint(n);
      uint32_t* lo = buf.add_uint(n);
      for (size_t i = 0; i < n; ++i) {
        const uint64_t u = bits_of(component(total[i], c));
        hi[i] = uint32_t(u >> 32);
        lo[i] = uint32_t(u);
      }
      for (auto [name, p] : {std::pair{fmt::format("sum.{}.hi", kRgb[c]), hi}, std::pair{fmt::format("sum.{}.lo", kRgb[c]), lo}}) {
        header.channels().insert(name, Imf::Channel(Imf::UINT));
        insert(fb, name, p, dw, b.width());
      }
    }
    uint32_t* cnt = buf.add_uint(n);
    for (size_t i = 0; i < n; ++i) cnt[i] = part.sums[i].n;
    header.channels().insert("sum.n", Imf::Channel(Imf::UINT));
    insert(fb, "sum.n", cnt, dw, b.width());
  } else {
    if (int(part.layers.size()) != part.pass_end - part.pass_begin) fail("part: {} layers for passes {}:{}", part.layers.size(), part.pass_begin, part.pass_end);
    total.assign(n, Film::Pixel{});
    for (const PassDelta& d : part.layers) {
      if (!(d.bounds == b) || d.n.size() != n) fail("part: pass {} covers other pixels than the part", d.pass);
      for (int c = 0; c < 3; ++c) {
        const std::string name = layer_name(d.pass, kRgb[c]);
        float* p = buf.add_float(n);
        for (size_t i = 0; i < n; ++i) component(total[i], c) += (p[i] = d.rgb[3 * i + size_t(c)]);
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        insert(fb, name, p, dw, b.width());
      }
      uint32_t* cnt = buf.add_uint(n);
      for (size_t i = 0; i < n; ++i) total[i].n += (cnt[i] = d.n[i]);
      const std::string name = layer_name(d.pass, "n");
      header.channels().insert(name, Imf::Channel(Imf::UINT));
      insert(fb, name, cnt, dw, b.width());
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (total[i].n)
      for (int c = 0; c < 3; ++c) mean[c][i] = float(component(total[i], c) / total[i].n);
  std::unique_ptr<Imf::OStream> stream = exr_output_stream(file);
  Imf::OutputFile out(*stream, header);
  out.setFrameBuffer(fb);
  out.writePixels(b.height());
}

RenderPart read_part(const std::string& path) {
  check_exr_before_open(path);
  Imf::InputFile file(path.c_str());
  const Imf::Header& header = file.header();
  const auto attr = [&](const char* name) -> std::string {
    const auto* a = header.findTypedAttribute<Imf::StringAttribute>(name);
    if (!a) fail("'{}' is not a manylight part (no {} attribute): render parts with --pixel-bounds / --passes-range", path, name);
    return a->value();
  };
  if (attr("manylight.part") != "1") fail("part '{}': unknown part version '{}'", path, attr("manylight.part"));
  RenderPart part;
  const std::string fp = attr("manylight.fingerprint");
  if (fp.size() != 16 || fp.find_first_not_of("0123456789abcdef") != std::string::npos)
    fail("part '{}': fingerprint '{}' is not 16 hex digits", path, fp);
  part.fingerprint = std::stoull(fp, nullptr, 16);
  part.method = attr("manylight.method");
  const std::string passes = attr("manylight.passes");
  const size_t colon = passes.find(':');
  if (colon == std::string::npos) fail("part '{}': manylight.passes is '{}', not a:b", path, passes);
  part.pass_begin = parse_int(path, "manylight.passes", passes.substr(0, colon));
  part.pass_end = parse_int(path, "manylight.passes", passes.substr(colon + 1));
  part.total_passes = parse_int(path, "manylight.total_passes", attr("manylight.total_passes"));
  part.total_spp = parse_int(path, "manylight.total_spp", attr("manylight.total_spp"));
  if (part.pass_begin >= part.pass_end || part.pass_end > part.total_passes || part.total_passes > (1 << 24))
    fail("part '{}': passes {}:{} of {} make no sense", path, part.pass_begin, part.pass_end, part.total_passes);
  const Imath::Box2i disp = header.displayWindow(), dw = header.dataWindow();
  if (disp.min.x != 0 || disp.min.y != 0 || disp.max.x < 0 || disp.max.y < 0)
    fail("part '{}': the display window does not start at (0, 0)", path);
  part.width = disp.max.x + 1;
  part.height = disp.max.y + 1;
  if (int64_t(part.width) * part.height > (int64_t(1) << 26)) fail("part '{}': film {}x{} is too large", path, part.width, part.height);
  part.bounds = PixelBounds{dw.min.x, dw.max.x + 1, dw.min.y, dw.max.y + 1};
  if (part.bounds.empty() || part.bounds.x0 < 0 || part.bounds.y0 < 0 || part.bounds.x1 > part.width || part.bounds.y1 > part.height)
    fail("part '{}': its pixels [{},{}) x [{},{}) are not inside the {}x{} film", path, part.bounds.x0, part.bounds.x1,
         part.bounds.y0, part.bounds.y1, part.width, part.height);
  const int layers = part.pass_begin == 0 ? 0 : part.pass_end - part.pass_begin;
  if (layers > kMaxLayers) fail("part '{}': {} passes in one part (at most {})", path, layers, kMaxLayers);
  // Allocated before OpenEXR reads (and decompresses) anything: bound it by what a part can hold.
  if (double(std::max(layers, 1)) * double(part.bounds.area()) > kMaxPartPixelPasses)
    fail("part '{}': {} passes of {} pixels is more than a part may hold (2^30 pixel-passes)", path, layers,
         part.bounds.area());
  const auto need = [&](const std::string& name, Imf::PixelType type) {
    const Imf::Channel* c = header.channels().findChannel(name);
    if (!c || c->type != type || c->xSampling != 1 || c->ySampling != 1)
      fail("part '{}': channel {} is missing or not a full-resolution {}", path, name, type == Imf::UINT ? "UINT" : "FLOAT");
  };
  const size_t n = part.bounds.area();
  const int bw = part.bounds.width();
  Buffers buf;
  Imf::FrameBuffer fb;
  std::vector<uint32_t*> sum_hi(3), sum_lo(3);
  uint32_t* sum_n = nullptr;
  std::vector<std::array<float*, 3>> layer_rgb(static_cast<size_t>(layers));
  std::vector<uint32_t*> layer_n(static_cast<size_t>(layers));
  if (layers == 0) {
    for (int c = 0; c < 3; ++c) {
      const std::string hi = fmt::format("sum.{}.hi", kRgb[c]), lo = fmt::format("sum.{}.lo", kRgb[c]);
      need(hi, Imf::UINT);
      need(lo, Imf::UINT);
      insert(fb, hi, sum_hi[size_t(c)] = buf.add_uint(n), dw, bw);
      insert(fb, lo, sum_lo[size_t(c)] = buf.add_uint(n), dw, bw);
    }
    need("sum.n", Imf::UINT);
    insert(fb, "sum.n", sum_n = buf.add_uint(n), dw, bw);
  } else {
    for (int k = 0; k < layers; ++k) {
      for (int c = 0; c < 3; ++c) {
        const std::string name = layer_name(part.pass_begin + k, kRgb[c]);
        need(name, Imf::FLOAT);
        insert(fb, name, layer_rgb[size_t(k)][size_t(c)] = buf.add_float(n), dw, bw);
      }
      const std::string name = layer_name(part.pass_begin + k, "n");
      need(name, Imf::UINT);
      insert(fb, name, layer_n[size_t(k)] = buf.add_uint(n), dw, bw);
    }
  }
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  if (layers == 0) {
    part.sums.resize(n);
    for (size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double v = double_of(sum_hi[size_t(c)][i], sum_lo[size_t(c)][i]);
        if (!std::isfinite(v) || v < 0) fail("part '{}': pixel {} has sum {} (not a film sum)", path, i, v);
        component(part.sums[i], c) = v;
      }
      part.sums[i].n = sum_n[i];
    }
  } else {
    for (int k = 0; k < layers; ++k) {
      PassDelta d;
      d.pass = part.pass_begin + k;
      d.bounds = part.bounds;
      d.rgb.resize(3 * n);
      d.n.assign(layer_n[size_t(k)], layer_n[size_t(k)] + n);
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
          const float v = layer_rgb[size_t(k)][size_t(c)][i];
          if (!std::isfinite(v) || v < 0) fail("part '{}': pass {} pixel {} has sum {} (not a film sum)", path, d.pass, i, v);
          d.rgb[3 * i + size_t(c)] = v;
        }
      part.layers.push_back(std::move(d));
    }
  }
  return part;
}

}  // namespace ml
