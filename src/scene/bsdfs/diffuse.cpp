// Mitsuba's `diffuse`; see diffuse.h.
#include "scene/bsdfs/diffuse.h"

#include <fmt/format.h>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"

namespace ml {

RGB Diffuse::f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return RGB(0.f);
  return reflectance_->eval(ctx.uv) * kInvPi;
}

float Diffuse::pdf(const BSDFContext&, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
  return cosine_hemisphere_pdf(wi);
}

BSDFSample Diffuse::sample(const BSDFContext& ctx, const Vec3& wo, float, Vec2 u2) const {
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

RGB Diffuse::albedo(const BSDFContext& ctx) const { return reflectance_->eval(ctx.uv); }

std::string Diffuse::to_string() const { return fmt::format("Diffuse[reflectance={}]", reflectance_->to_string()); }

void Diffuse::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

BSDFRef make_diffuse(TextureRef reflectance) {
  if (!reflectance) fail("diffuse: the 'reflectance' texture is missing");
  return std::make_shared<Diffuse>(std::move(reflectance));
}

}  // namespace ml
