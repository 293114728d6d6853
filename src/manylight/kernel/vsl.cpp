#include "manylight/kernel/vsl.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <queue>

#include "core/error.h"
#include "core/parallel.h"
#include "core/rng.h"

namespace ml {

namespace {

// An implicit kd-tree: the index array is arranged so that each range [lo, hi) has its median
// (on the axis of largest extent) at mid = (lo + hi) / 2, smaller coordinates before it.
struct KdTree {
  const std::vector<Vec3>& pts;
  std::vector<uint32_t> idx;
  std::vector<uint8_t> axis;  // split axis of the range whose median sits at that slot

  explicit KdTree(const std::vector<Vec3>& p) : pts(p), idx(p.size()), axis(p.size(), 0) {
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
    build(0, idx.size());
  }
  void build(size_t lo, size_t hi) {
    if (hi - lo <= 1) return;
    AABB box;
    for (size_t i = lo; i < hi; ++i) box.expand(pts[idx[i]]);
    Vec3 e = box.hi - box.lo;
    int a = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    size_t mid = (lo + hi) / 2;
    std::nth_element(idx.begin() + long(lo), idx.begin() + long(mid), idx.begin() + long(hi),
                     [&](uint32_t l, uint32_t r) { return pts[l][a] < pts[r][a]; });
    axis[mid] = uint8_t(a);
    build(lo, mid);
    build(mid + 1, hi);
  }
  // The k nearest points to q other than `self`, as a max-heap of squared distances.
  void query(size_t lo, size_t hi, const Vec3& q, uint32_t self, size_t k, std::priority_queue<float>& heap) const {
    if (lo >= hi) return;
    size_t mid = (lo + hi) / 2;
    uint32_t i = idx[mid];
    if (i != self) {
      float d2 = length_squared(pts[i] - q);
      if (heap.size() < k) {
        heap.push(d2);
      } else if (d2 < heap.top()) {
        heap.pop();
        heap.push(d2);
      }
    }
    if (hi - lo == 1) return;
    int a = axis[mid];
    float delta = q[a] - pts[i][a];
    size_t near_lo = delta < 0 ? lo : mid + 1, near_hi = delta < 0 ? mid : hi;
    size_t far_lo = delta < 0 ? mid + 1 : lo, far_hi = delta < 0 ? hi : mid;
    query(near_lo, near_hi, q, self, k, heap);
    if (heap.size() < k || delta * delta < heap.top()) query(far_lo, far_hi, q, self, k, heap);
  }
};

uint32_t float_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

}  // namespace

std::vector<float> kth_nearest_distances(const std::vector<Vec3>& points, int k) {
  if (k < 1) fail("kth_nearest_distances: k must be at least 1, not {}", k);
  std::vector<float> out(points.size(), 0.f);
  if (points.size() < 2) return out;
  KdTree tree(points);
  size_t kk = std::min(size_t(k), points.size() - 1);
  parallel_for(points.size(), 256, [&](size_t b, size_t e) {
    for (size_t j = b; j < e; ++j) {
      std::priority_queue<float> heap;
      tree.query(0, points.size(), points[j], uint32_t(j), kk, heap);
      out[j] = std::sqrt(heap.top());
    }
  });
  return out;
}

VSLKernel::VSLKernel(const VSLOptions& o) : o_(o), point_(kInfinity, kInfinity) {
  if (!(o_.radius >= 0.f) || std::isinf(o_.radius))
    fail("vsl: vsl_radius must be a finite positive number (or 0 for the density rule), not {}", o_.radius);
  if (o_.k < 1) fail("vsl: vsl_k must be at least 1, not {}", o_.k);
  if (!(o_.k_factor > 0.f) || std::isinf(o_.k_factor)) fail("vsl: vsl_factor must be positive, not {}", o_.k_factor);
  if (o_.samples < 1 || o_.samples > 4096) fail("vsl: vsl_samples must be in [1, 4096], not {}", o_.samples);
  if (!(o_.max_radius >= 0.f) || std::isinf(o_.max_radius))
    fail("vsl: vsl_max_radius must be a finite non-negative fraction of the scene radius (0: no cap), not {}",
         o_.max_radius);
}

void VSLKernel::prepare(const Scene& scene, const VPLSet& vpls) {
  point_.prepare(scene, vpls);
  prepared_set_ = &vpls;
  radii_.assign(vpls.size(), 0.f);
  prepared_.assign(vpls.size(), Prepared{});
  for (size_t j = 0; j < vpls.size(); ++j)
    if (vpls.vpls[j].type() == VPLType::Surface) prepared_[j] = prepare_one(scene, vpls.vpls[j]);
  std::vector<Vec3> pts;  // every surface VPL: they all make up the local density
  std::vector<size_t> which;
  bool need_density = false;
  for (size_t j = 0; j < vpls.size(); ++j) {
    const VPL& v = vpls.vpls[j];
    if (v.type() != VPLType::Surface) continue;
    pts.push_back(v.p);
    which.push_back(j);
    if (j < own_radii_.size() && own_radii_[j] > 0.f) {
      radii_[j] = own_radii_[j];
    } else if (o_.radius > 0.f) {
      radii_[j] = o_.radius;
    } else {
      need_density = true;
    }
  }
  if (!need_density) return;
  // The density rule (Hašan et al. 2009: the radius follows the local VPL spacing, so the
  // blur shrinks as VPLs are added) for the surface VPLs without a radius of their own.
  std::vector<float> d = kth_nearest_distances(pts, o_.k);
  // A scene with no extent (no geometry built: kernel tests) has nothing to cap against.
  const float cap = o_.max_radius > 0.f && scene.bounding_radius() > 0.f ? o_.max_radius * scene.bounding_radius()
                                                                         : kInfinity;
  for (size_t i = 0; i < pts.size(); ++i)
    if (radii_[which[i]] == 0.f) radii_[which[i]] = std::min(o_.k_factor * d[i], cap);
}

KernelEval VSLKernel::eval(const Scene& scene, const Receiver& r, const VPL& vpl) const {
  return eval_radius(scene, r, vpl, o_.radius);
}

KernelEval VSLKernel::eval_index(const Scene& scene, const Receiver& r, const VPLSet& vpls, size_t j) const {
  if (&vpls != prepared_set_ || j >= radii_.size()) return eval(scene, r, vpls.vpls[j]);
  if (radii_[j] <= 0.f) return point_.eval_index(scene, r, vpls, j);
  return eval_sphere(scene, r, vpls.vpls[j], radii_[j], prepared_[j]);
}

VSLKernel::Prepared VSLKernel::prepare_one(const Scene& scene, const VPL& vpl) {
  Prepared c;
  c.frame = Frame::from_normal(vpl.normal());
  c.inc_local = c.frame.to_local(vpl.incident());
  c.flux_f = vpl.flux;
  c.smooth = vpl.smooth();
  c.ng = c.smooth ? vpl.geometric_normal() : c.frame.n;
  const BSDF& b = *scene.bsdfs[vpl.index()];
  if (b.is_lambertian()) {
    // f_y is one value on the incident side (zero if that is the back of a one-sided BSDF).
    c.incident_side = c.inc_local.z >= 0.f ? 1.f : -1.f;
    c.flux_f = vpl.flux * b.f(BSDFContext{vpl.uv, TransportMode::Radiance}, Vec3(0.f, 0.f, c.incident_side), c.inc_local);
    c.lambertian = true;
  }
  return c;
}

KernelEval VSLKernel::eval_radius(const Scene& scene, const Receiver& r, const VPL& vpl, float radius) const {
  if (vpl.type() != VPLType::Surface || !(radius > 0.f)) return point_.eval(scene, r, vpl);
  return eval_sphere(scene, r, vpl, radius, prepare_one(scene, vpl));
}

KernelEval VSLKernel::eval_sphere(const Scene& scene, const Receiver& r, const VPL& vpl, float radius,
                                  const Prepared& c) const {
  KernelEval out;
  if (vpl.depth > r.max_vpl_depth) return out;
  const SurfaceInteraction& si = r.si;
  Vec3 d = vpl.p - si.p;
  float dist2 = length_squared(d);
  if (!(dist2 > 0.f)) return out;
  // The sphere stands for light the VPL's surface reflects to the side its light came from:
  // a receiver behind that plane, or on it but facing the other way (the far side of a thin
  // wall, where the sphere pokes through), gets nothing.
  {
    const Vec3 n_out = c.inc_local.z >= 0.f ? c.ng : -c.ng;  // the side the VPL reflects to
    const Vec3 n_view = r.wo.z >= 0.f ? r.ng_aligned : -r.ng_aligned;  // the side x is seen from
    const float h = -dot(n_out, d);                          // x's height above that plane
    const float min2 = kMinGeometricCos * kMinGeometricCos * dist2;
    if (h * h <= min2) {
      if (dot(n_out, n_view) <= 0.f) return out;
    } else if (h < 0.f) {
      return out;
    }
    // Likewise the VPL must lie in front of x's surface as x is seen (a reflecting x; a
    // transmitting one takes light from behind too).
    const float e = dot(n_view, d);
    if (e < 0.f && e * e > min2 && !(si.bsdf->lobes() & kLobeTransmission)) return out;
    // Outside the sphere its centre must also lie on a side of x both of x's normals agree
    // on (receiver_accepts): visibility is the centre's ray alone, so a sphere under x's
    // true surface would light x through it.
    if (dist2 > radius * radius && !receiver_accepts_world(r, d, dot(si.ns(), d))) return out;
  }
  const bool fast = c.lambertian && r.lambertian;
  if (fast) {
    // Both f's constant on their sides. Every point of the sphere lies on one side of a plane
    // when the centre is farther than r from it: then the sides decide the whole cone.
    float sx = dot(si.ns(), d), sy = -dot(c.frame.n, d);
    if ((sx * r.wo.z < 0.f && std::abs(sx) > radius) || (sy * c.incident_side < 0.f && std::abs(sy) > radius))
      return out;
    if (c.flux_f.is_black() || r.f_lambert.is_black()) return out;
  }
  float dist = std::sqrt(dist2);
  // The cone: around x -> y with sin θmax = r / d; 1 - cos θmax in the cancellation-free form
  // sin² / (1 + cos), so that r -> 0 keeps full precision (the point-kernel limit).
  Frame cone;
  float one_minus_cos;
  if (dist > radius) {
    float s2 = (radius / dist) * (radius / dist);
    one_minus_cos = s2 / (1.f + std::sqrt(std::max(0.f, 1.f - s2)));
    cone = Frame::from_normal(d / dist);
  } else {
    // Inside the sphere: the hemisphere on the side x is seen from (Hašan et al. 2009).
    one_minus_cos = 1.f;
    cone = Frame::from_normal(r.wo.z >= 0.f ? si.ns() : -si.ns());
  }
  const float solid_angle = 2.f * kPi * one_minus_cos;
  const Frame& fy_frame = c.frame;
  const Vec3 inc_local = c.inc_local;
  const BSDF& bsdf_y = *scene.bsdfs[vpl.index()];
  const BSDFContext ctx_y{vpl.uv, TransportMode::Radiance};
  PCG32 rng(hash_combine(hash_combine(float_bits(si.p.x), float_bits(si.p.y)), float_bits(si.p.z)),
            hash_combine(hash_combine(float_bits(vpl.p.x), float_bits(vpl.p.y)), float_bits(vpl.p.z)));
  RGB sum;
  float sum_fast = 0.f;
  const int n = o_.samples;
  for (int i = 0; i < n; ++i) {
    float omc = (float(i) + rng.next_float()) / float(n) * one_minus_cos;
    float cos_t = 1.f - omc, sin_t = std::sqrt(std::max(0.f, omc * (2.f - omc)));
    float phi = 2.f * kPi * rng.next_float();
    Vec3 w = cone.to_world(Vec3(std::cos(phi) * sin_t, std::sin(phi) * sin_t, cos_t));
    if (fast) {
      float cx = dot(si.ns(), w), cy = -dot(c.frame.n, w);
      // No shading-normal leaks at either end (receiver_accepts, VPL::emits_toward).
      if (c.smooth && !consistent_side(cy, -dot(c.ng, w), 1.f)) continue;
      if (cx * r.wo.z > 0.f && cy * c.incident_side > 0.f && receiver_accepts_world(r, w, cx))
        sum_fast += std::abs(cx * cy);
      continue;
    }
    if (c.smooth && !consistent_side(-dot(c.frame.n, w), -dot(c.ng, w), 1.f)) continue;
    Vec3 wi_x = si.to_local(w);
    RGB fx = receiver_f(r, wi_x);
    if (fx.is_black()) continue;
    Vec3 wo_y = fy_frame.to_local(-w);
    RGB fy = bsdf_y.f(ctx_y, wo_y, inc_local);
    if (fy.is_black()) continue;
    sum += fx * fy * (std::abs(wi_x.z) * std::abs(wo_y.z));
  }
  if (fast) sum = r.f_lambert * c.flux_f * sum_fast;
  if (sum.is_black()) return out;
  // Φ / (π r²) times the Monte Carlo estimate (Ω / n) Σ of the cone integral (the fast path
  // has Φ f_y folded into flux_f).
  out.value = out.unbounded = (fast ? sum : vpl.flux * sum) * (solid_angle / (float(n) * kPi * radius * radius));
  out.shadow = si.spawn_to(vpl.p);
  return out;
}

std::string VSLKernel::to_string() const {
  if (o_.radius > 0.f) return fmt::format("virtual spherical lights (radius {}, {} cone samples)", o_.radius, o_.samples);
  return fmt::format("virtual spherical lights (radius {} x distance to the {}th nearest VPL, at most {} x the scene "
                     "radius, {} cone samples)",
                     o_.k_factor, o_.k, o_.max_radius, o_.samples);
}

std::vector<StageParam> vsl_kernel_params() {
  const VSLOptions d;
  return {{"vsl_radius", fmt::format("{}", d.radius), "sphere radius; 0: vsl_factor x the distance to the vsl_k-th nearest VPL"},
          {"vsl_k", fmt::format("{}", d.k), "density rule: which nearest neighbour"},
          {"vsl_factor", fmt::format("{}", d.k_factor), "density rule: factor on that distance"},
          {"vsl_samples", fmt::format("{}", d.samples), "cone directions per matrix entry"},
          {"vsl_max_radius", fmt::format("{}", d.max_radius), "cap on density-rule radii, a fraction of the scene radius (0: none)"}};
}

std::unique_ptr<VPLKernel> create_vsl_kernel(const ParamSet& p) {
  const bool clamp = p.has("clamp") && parse_positive_or_none(p, "clamp") < kInfinity;
  const bool clamping = p.has("clamping") && p.get_float("clamping", 0.f) > 0.f;
  for (const char* bound : {"clamp", "clamping"})
    if (std::string(bound) == "clamp" ? clamp : clamping)
      fail("{}: kernel 'vsl' has no G bound to set ('{}' is a parameter of kernel 'point'): virtual spherical lights "
           "replace the bound",
           p.origin(bound), bound);
  VSLOptions o;
  o.radius = p.get_float("vsl_radius", o.radius);
  o.k = p.get_int("vsl_k", o.k);
  o.k_factor = p.get_float("vsl_factor", o.k_factor);
  o.samples = p.get_int("vsl_samples", o.samples);
  o.max_radius = p.get_float("vsl_max_radius", o.max_radius);
  return std::make_unique<VSLKernel>(o);
}

}  // namespace ml
