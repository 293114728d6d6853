// Mitsuba 0.6's `phong`; see phong.h.
#include "scene/bsdfs/phong.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/sample_util.h"

namespace ml {

Phong::Phong(TextureRef kd, TextureRef ks, float n) : kd_(std::move(kd)), ks_(std::move(ks)), n_(n) {
  float d = kd_->mean().luminance(), s = ks_->mean().luminance();
  spec_weight_ = (d + s) > 0.f ? s / (d + s) : 0.5f;
}

RGB Phong::f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return RGB(0.f);
  RGB v = kd_->eval(ctx.uv) * kInvPi;
  float ca = dot(wi, reflect(wo, Vec3(0, 0, 1)));
  if (ca > 0.f) v += ks_->eval(ctx.uv) * ((n_ + 2.f) * kInv2Pi * std::pow(ca, n_));
  return v;
}

float Phong::pdf(const BSDFContext&, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
  float ca = dot(wi, reflect(wo, Vec3(0, 0, 1)));
  float spec = ca > 0.f ? (n_ + 1.f) * kInv2Pi * std::pow(ca, n_) : 0.f;
  return spec_weight_ * spec + (1.f - spec_weight_) * wi.z * kInvPi;
}

BSDFSample Phong::sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const {
  BSDFSample s;
  if (wo.z <= 0.f) return s;
  uint32_t lobe;
  if (u1 < spec_weight_) {
    // cos(alpha) = u^(1 / (n + 1)) has density (n + 1) / (2 pi) cos^n around the axis.
    float cos_a = std::pow(u2.x, 1.f / (n_ + 1.f));
    float sin_a = std::sqrt(std::max(0.f, 1.f - cos_a * cos_a));
    float phi = 2.f * kPi * u2.y;
    Frame lobe_frame = Frame::from_normal(reflect(wo, Vec3(0, 0, 1)));
    s.wi = lobe_frame.to_world(Vec3(sin_a * std::cos(phi), sin_a * std::sin(phi), cos_a));
    lobe = kLobeGlossy | kLobeReflection;
  } else {
    s.wi = square_to_cosine_hemisphere(u2);
    lobe = kLobeDiffuse | kLobeReflection;
  }
  return finish_mixture_sample(*this, ctx, wo, s.wi, lobe);
}

RGB Phong::albedo(const BSDFContext& ctx) const { return kd_->eval(ctx.uv) + ks_->eval(ctx.uv); }

std::string Phong::to_string() const {
  return fmt::format("Phong[kd={}, ks={}, exponent={}]", kd_->to_string(), ks_->to_string(), n_);
}

BSDFRef Phong::with_textures_at(const BSDFContext& ctx) const {
  if (kd_->is_constant() && ks_->is_constant()) return nullptr;
  auto c = std::make_shared<Phong>(*this);  // keeps spec_weight_ from the textures' means
  c->kd_ = texture_at(kd_, ctx.uv);
  c->ks_ = texture_at(ks_, ctx.uv);
  return c;
}

void Phong::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

BSDFRef make_phong(TextureRef kd, TextureRef ks, float exponent) {
  if (!kd || !ks) fail("phong: the '{}' texture is missing", !kd ? "kd" : "ks");
  if (!(exponent >= 0.f) || !std::isfinite(exponent)) fail("phong: exponent must be finite and >= 0, got {}", exponent);
  return std::make_shared<Phong>(std::move(kd), std::move(ks), exponent);
}

}  // namespace ml
