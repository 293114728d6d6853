// Lambertian reflection, Mitsuba's `diffuse`: f = reflectance / pi on the front side only
// (Mitsuba's one-sided convention; `twosided` mirrors it). Parameters: reflectance (texture).
#include <algorithm>

#include <fmt/format.h>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/bsdfs.h"

namespace ml {

namespace {

class Diffuse final : public BSDF {
 public:
  explicit Diffuse(TextureRef r) : reflectance_(std::move(r)) {}

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override {
    if (wo.z <= 0.f || wi.z <= 0.f) return RGB(0.f);
    return reflectance_->eval(ctx.uv) * kInvPi;
  }

  float pdf(const BSDFContext&, const Vec3& wo, const Vec3& wi) const override {
    if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
    return cosine_hemisphere_pdf(wi);
  }

  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float, Vec2 u2) const override {
    BSDFSample s;
    if (wo.z <= 0.f) return s;
    s.wi = square_to_cosine_hemisphere(u2);
    s.pdf = cosine_hemisphere_pdf(s.wi);
    if (!(s.pdf > 0.f)) return BSDFSample{};
    // f cos / pdf = (R / pi) cos / (cos / pi) = R.
    s.weight = reflectance_->eval(ctx.uv);
    s.lobe = kLobeDiffuse | kLobeReflection;
    return s;
  }

  uint32_t lobes() const override { return kLobeDiffuse | kLobeReflection; }
  bool is_lambertian() const override { return true; }
  RGB albedo(const BSDFContext& ctx) const override { return reflectance_->eval(ctx.uv); }
  // Exact: f cos peaks at wi = n.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const override {
    return wo.z > 0.f ? reflectance_->eval(ctx.uv).max_component() * kInvPi : 0.f;
  }
  float max_f(const BSDFContext& ctx, const Vec3& wo) const override { return max_f_cos(ctx, wo); }
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const override { return max_f_cos(ctx, wo); }
  float max_lobe_f_cos_off_mirror(const BSDFContext&, const Vec3&, float) const override { return 0.f; }
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const override {
    return max_f_cos(ctx, wo) * std::clamp(cos_max, 0.f, 1.f);
  }
  std::string to_string() const override { return fmt::format("Diffuse[reflectance={}]", reflectance_->to_string()); }

 private:
  TextureRef reflectance_;
};

}  // namespace

BSDFRef make_diffuse(TextureRef reflectance) {
  if (!reflectance) fail("diffuse: the 'reflectance' texture is missing");
  return std::make_shared<Diffuse>(std::move(reflectance));
}

}  // namespace ml
