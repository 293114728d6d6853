// Environment map (Mitsuba `envmap`): a lat-long (equirectangular) image of the radiance arriving
// from infinitely far away, times `scale`, rotated by world_from_light.
//
// Direction mapping, exactly Mitsuba 3's envmap.cpp (local frame: +y is up):
//   theta = v pi, phi = u 2 pi,  d = (sin phi sin theta, cos theta, -cos phi sin theta),
//   inverse u = atan2(d.x, -d.z) / (2 pi) (wrapped to [0,1)), v = theta / pi.
// Texel positions, also Mitsuba's: column i is centred at u = (i + 1/2) / W (its half-texel
// shift) and row j at theta = j pi / (H - 1), so the first and last rows sit on the poles.
// Mitsuba interpolates bilinearly between those centres; we look up the NEAREST texel, so that
// radiance is piecewise constant on texel regions (column: phi in [i, i+1) 2pi/W; row: theta
// within half a row spacing of j pi/(H-1), clipped to [0, pi]) and importance sampling can match
// it exactly.
//
// Sampling: a texel with probability proportional to luminance * solid angle (the texel-exact
// form of Mitsuba's luminance * sin(theta) weight), through Distribution2D, then a direction
// uniform in solid angle inside that texel (phi uniform, cos theta uniform over the row's band).
// The solid-angle pdf is therefore constant per texel, pdf = pmf / Omega_texel, with no
// 1/sin(theta) blow-up at the poles, and it is > 0 wherever the map is non-zero (luminance of a
// non-negative, non-black RGB is positive).
// sample_le: that direction, the origin on the disk of the scene's bounding radius r facing it
// (Mitsuba envmap::sample_ray), pdf_pos = 1/(pi r^2), so E[weight] = pi r^2 int L dw = power().
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/lights.h"

namespace ml {
namespace {

class EnvmapLight final : public Light {
 public:
  EnvmapLight(int width, int height, std::vector<RGB> texels, float scale, const Transform& world_from_light)
      : w_(width), h_(height), texels_(std::move(texels)), scale_(scale) {
    if (width <= 0 || height <= 0) fail("envmap light: image size {}x{} is empty", width, height);
    if (texels_.size() != size_t(width) * size_t(height))
      fail("envmap light: {} texels given for a {}x{} image", texels_.size(), width, height);
    if (!(scale >= 0.f) || !std::isfinite(scale)) fail("envmap light: scale {} must be finite and non-negative", scale);
    for (size_t k = 0; k < texels_.size(); ++k)
      if (!texels_[k].is_finite() || texels_[k].has_negative())
        fail("envmap light ({}x{}): texel ({}, {}) = ({}, {}, {}) must be finite and non-negative", width, height,
             k % size_t(width), k / size_t(width), texels_[k].r, texels_[k].g, texels_[k].b);
    set_rotation(world_from_light);

    // Row bands in theta, with 1 -/+ cos theta of both edges in double (accurate near the poles).
    band_.resize(size_t(h_));
    const double dtheta = h_ > 1 ? double(kPi) / double(h_ - 1) : 0.0;
    for (int j = 0; j < h_; ++j) {
      double lo = j == 0 ? 0.0 : (j - 0.5) * dtheta, hi = j == h_ - 1 ? double(kPi) : (j + 0.5) * dtheta;
      Band& b = band_[size_t(j)];
      b.omc_lo = float(2.0 * std::sin(0.5 * lo) * std::sin(0.5 * lo));  // 1 - cos(lo)
      b.omc_hi = float(2.0 * std::sin(0.5 * hi) * std::sin(0.5 * hi));
      b.opc_lo = float(2.0 * std::cos(0.5 * lo) * std::cos(0.5 * lo));  // 1 + cos(lo)
      b.opc_hi = float(2.0 * std::cos(0.5 * hi) * std::cos(0.5 * hi));
      b.north = lo + hi < double(kPi);
      // cos(lo) - cos(hi) = 2 sin((hi+lo)/2) sin((hi-lo)/2), times the column's 2 pi / W.
      b.omega = float(2.0 * std::sin(0.5 * (hi + lo)) * std::sin(0.5 * (hi - lo)) * 2.0 * double(kPi) / double(w_));
    }
    std::vector<float> weights(texels_.size());
    RGB sum(0.f);  // int L dw / scale, exact for the piecewise-constant map
    for (int j = 0; j < h_; ++j) {
      double r = 0, g = 0, bl = 0;
      for (int i = 0; i < w_; ++i) {
        size_t k = size_t(j) * size_t(w_) + size_t(i);
        const RGB& t = texels_[k];
        weights[k] = t.luminance() * band_[size_t(j)].omega;
        r += t.r;
        g += t.g;
        bl += t.b;
      }
      double om = band_[size_t(j)].omega;
      sum += RGB(float(r * om), float(g * om), float(bl * om));
    }
    radiance_integral_ = sum * scale_;
    dist_ = Distribution2D(weights, w_, h_);
  }

  LightKind kind() const override { return LightKind::Envmap; }

  void preprocess(const Vec3& scene_center, float scene_radius) override {
    if (!is_finite(scene_center) || !(scene_radius > 0.f) || !std::isfinite(scene_radius))
      fail("envmap light: scene bounding sphere (centre {}, radius {}) is not usable", ml::to_string(scene_center),
           scene_radius);
    center_ = scene_center;
    radius_ = scene_radius;
  }

  LightSampleLi sample_li(const Vec3& ref, Vec2 u) const override {
    (void)ref;
    LightSampleLi s;
    Vec3 wi;
    if (!sample_direction(u, wi)) return s;
    // L and pdf are evaluated from the returned direction, so that (L, pdf) here equal
    // (le_infinite, pdf_li) there even where rounding put the direction on a texel edge.
    s.wi = wi;
    s.L = le_infinite(wi);
    s.pdf = pdf_li(ref, wi, Vec3(), Vec3());
    return s;
  }

  float pdf_li(const Vec3&, const Vec3& wi, const Vec3&, const Vec3&) const override {
    int i, j;
    texel_of(to_local(wi), i, j);
    return texel_pdf(i, j);
  }

  RGB le_infinite(const Vec3& dir) const override {
    int i, j;
    texel_of(to_local(dir), i, j);
    return texels_[size_t(j) * size_t(w_) + size_t(i)] * scale_;
  }

  LightSampleLe sample_le(Vec2 u_pos, Vec2 u_dir) const override {
    LightSampleLe s;
    Vec3 w;  // toward the environment; the ray travels along -w
    if (!sample_direction(u_dir, w)) return s;
    float pdf_dir = pdf_li(Vec3(), w, Vec3(), Vec3());
    if (!(pdf_dir > 0.f)) return s;
    Vec2 d = square_to_concentric_disk(u_pos);
    s.p = center_ + (Frame::from_normal(w).to_world(Vec3(d.x, d.y, 0.f)) + w) * radius_;
    s.dir = -w;
    s.pdf_pos = 1.f / (kPi * radius_ * radius_);
    s.pdf_dir = pdf_dir;
    s.weight = le_infinite(w) / (s.pdf_pos * s.pdf_dir);
    return s;
  }

  RGB power() const override { return radiance_integral_ * (kPi * radius_ * radius_); }

  LightParams params() const override {
    LightParams p;
    p.kind = LightKind::Envmap;
    Mat4 m;
    for (int r = 0; r < 3; ++r) {
      m(r, 0) = rx_[r];
      m(r, 1) = ry_[r];
      m(r, 2) = rz_[r];
    }
    p.world_from_light = Transform(m);
    p.width = w_;
    p.height = h_;
    p.texels = &texels_;
    p.scale = scale_;
    return p;
  }
  std::string to_string() const override {
    RGB mean = radiance_integral_ * kInv4Pi;
    return fmt::format("envmap[res={}x{}, scale={}, mean radiance=({}, {}, {}), to_world=[x {}, y {}, z {}], "
                       "bsphere=({}, {})]",
                       w_, h_, scale_, mean.r, mean.g, mean.b, ml::to_string(rx_), ml::to_string(ry_),
                       ml::to_string(rz_), ml::to_string(center_), radius_);
  }

 private:
  struct Band {
    float omc_lo, omc_hi, opc_lo, opc_hi;  // 1 - cos and 1 + cos of the band's theta edges
    float omega;                           // solid angle of one texel of this row
    bool north;                            // which form keeps precision for this band
  };

  // Only rotations (and mirrors) keep solid angle, which the pdf relies on: a uniform scale
  // is divided out, anything else is an error.
  void set_rotation(const Transform& t) {
    Vec3 c[3] = {t.vector(Vec3(1, 0, 0)), t.vector(Vec3(0, 1, 0)), t.vector(Vec3(0, 0, 1))};
    float s = length(c[0]);
    if (!(s > 0.f) || !std::isfinite(s)) fail("envmap light: to_world is degenerate");
    for (int a = 0; a < 3; ++a) {
      if (std::abs(length(c[a]) / s - 1.f) > 1e-3f)
        fail("envmap light: to_world must be a rotation (non-uniform scale found)");
      for (int b = a + 1; b < 3; ++b)
        if (std::abs(dot(c[a], c[b])) > 1e-3f * s * s) fail("envmap light: to_world must be a rotation (shear found)");
    }
    rx_ = c[0] / s;
    ry_ = c[1] / s;
    rz_ = c[2] / s;
  }
  Vec3 to_world(const Vec3& v) const { return rx_ * v.x + ry_ * v.y + rz_ * v.z; }
  Vec3 to_local(const Vec3& v) const { return {dot(v, rx_), dot(v, ry_), dot(v, rz_)}; }

  // The texel whose region contains local direction d (Mitsuba's direction_to_uv, nearest row).
  void texel_of(const Vec3& d, int& i, int& j) const {
    float u = std::atan2(d.x, -d.z) * kInv2Pi;
    if (u < 0.f) u += 1.f;
    i = std::clamp(int(u * float(w_)), 0, w_ - 1);
    // atan2 rather than acos(d.y): accurate next to the poles.
    float theta = std::atan2(std::sqrt(d.x * d.x + d.z * d.z), d.y);
    j = h_ == 1 ? 0 : std::clamp(int(std::floor(theta * kInvPi * float(h_ - 1) + 0.5f)), 0, h_ - 1);
  }

  float texel_pdf(int i, int j) const {
    // Distribution2D's density is constant over the texel's cell of [0,1)^2, so its value at
    // the cell centre / (W H) is the texel's probability.
    Vec2 centre((float(i) + 0.5f) / float(w_), (float(j) + 0.5f) / float(h_));
    float pmf = dist_.pdf(centre) / (float(w_) * float(h_));
    return pmf > 0.f ? pmf / band_[size_t(j)].omega : 0.f;
  }

  bool sample_direction(Vec2 u, Vec3& w) const {
    float pdf2 = 0.f;
    Vec2 p = dist_.sample(u, &pdf2);
    if (!(pdf2 > 0.f)) return false;
    float x = p.x * float(w_), y = p.y * float(h_);
    int i = std::clamp(int(x), 0, w_ - 1), j = std::clamp(int(y), 0, h_ - 1);
    float fx = std::clamp(x - float(i), 0.f, 1.f), fy = std::clamp(y - float(j), 0.f, 1.f);
    const Band& b = band_[size_t(j)];
    float cos_t, sin_t;
    if (b.north) {
      float omc = b.omc_lo + fy * (b.omc_hi - b.omc_lo);
      cos_t = 1.f - omc;
      sin_t = std::sqrt(std::max(0.f, omc * (2.f - omc)));
    } else {
      float opc = b.opc_lo + fy * (b.opc_hi - b.opc_lo);
      cos_t = opc - 1.f;
      sin_t = std::sqrt(std::max(0.f, opc * (2.f - opc)));
    }
    float phi = 2.f * kPi * (float(i) + fx) / float(w_);
    w = normalize(to_world(Vec3(std::sin(phi) * sin_t, cos_t, -std::cos(phi) * sin_t)));
    return true;
  }

  int w_, h_;
  std::vector<RGB> texels_;  // row 0 at theta = 0 (local +y), column 0 at phi = pi / W
  float scale_;
  Vec3 rx_{1, 0, 0}, ry_{0, 1, 0}, rz_{0, 0, 1};  // columns of the rotation world_from_light
  std::vector<Band> band_;
  Distribution2D dist_;
  RGB radiance_integral_;  // scale * int L dw over the sphere
  // Mitsuba's default until the scene is known: the unit sphere at the origin.
  Vec3 center_{0.f, 0.f, 0.f};
  float radius_ = 1.f;
};

}  // namespace

LightPtr make_envmap_light(int width, int height, std::vector<RGB> texels, float scale,
                           const Transform& world_from_light) {
  return std::make_unique<EnvmapLight>(width, height, std::move(texels), scale, world_from_light);
}

}  // namespace ml
