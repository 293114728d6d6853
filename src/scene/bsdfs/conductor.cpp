// Mitsuba's `conductor`: a smooth metal, a Dirac mirror lobe weighted by the exact conductor
// Fresnel reflectance F(cos; eta + i k) times specular_reflectance, one-sided. f() and pdf()
// are zero; sample() returns the mirror direction with pdf 1. Parameters: eta, k (complex IOR
// relative to the exterior, per RGB channel), specular_reflectance (texture).
#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

namespace {

class Conductor final : public BSDF {
 public:
  Conductor(RGB eta, RGB k, TextureRef spec) : eta_(eta), k_(k), spec_(std::move(spec)) {}

  RGB f(const BSDFContext&, const Vec3&, const Vec3&) const override { return RGB(0.f); }
  float pdf(const BSDFContext&, const Vec3&, const Vec3&) const override { return 0.f; }

  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float, Vec2) const override {
    BSDFSample s;
    if (wo.z <= 0.f) return s;
    s.wi = reflect_local(wo);
    s.pdf = 1.f;
    s.weight = spec_->eval(ctx.uv) * fresnel_conductor(wo.z, eta_, k_);
    s.lobe = kLobeSpecular | kLobeReflection;
    return s;
  }

  uint32_t lobes() const override { return kLobeSpecular | kLobeReflection; }
  RGB albedo(const BSDFContext& ctx) const override { return spec_->eval(ctx.uv) * fresnel_conductor(1.f, eta_, k_); }
  // Exact for f(): a Dirac lobe is never reached through f(), which is zero everywhere.
  float max_f_cos(const BSDFContext&, const Vec3&) const override { return 0.f; }
  float max_f(const BSDFContext&, const Vec3&) const override { return 0.f; }  // f is zero: only delta lobes
  std::string to_string() const override {
    return fmt::format("Conductor[eta=({}, {}, {}), k=({}, {}, {}), specular_reflectance={}]", eta_.r, eta_.g, eta_.b,
                       k_.r, k_.g, k_.b, spec_->to_string());
  }

 private:
  RGB eta_, k_;
  TextureRef spec_;
};

}  // namespace

BSDFRef make_conductor(RGB eta, RGB k, TextureRef specular_reflectance) {
  if (!specular_reflectance) fail("conductor: the 'specular_reflectance' texture is missing");
  if (!eta.is_finite() || !k.is_finite() || eta.has_negative() || k.has_negative())
    fail("conductor: eta and k must be finite and non-negative, got eta=({}, {}, {}), k=({}, {}, {})", eta.r, eta.g,
         eta.b, k.r, k.g, k.b);
  return std::make_shared<Conductor>(eta, k, std::move(specular_reflectance));
}

}  // namespace ml
