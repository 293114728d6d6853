#include "manylight/compensate/screen_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "core/error.h"
#include "core/parallel.h"
#include "core/sampler.h"

namespace ml {

float screen_pixel_area(const Vec3& eye, const Vec3& p, const Vec3& ng, float omega, float min_cos) {
  Vec3 d = p - eye;
  float dist2 = length_squared(d);
  if (!(dist2 > 0.f)) return 0.f;
  float c = std::abs(dot(ng, d)) / std::sqrt(dist2);
  return omega * dist2 / std::max(c, min_cos);
}

namespace {

// One node of the screen quadtree: a group of up to 2^l x 2^l pixels.
struct Node {
  AABB box;
  float area = 0.f;
  Vec3 ap, an;  // area-weighted sums of position and normal
  RGB av;       // area-weighted sum of the radiance being gathered
};

struct Pyramid {
  std::vector<std::vector<Node>> levels;
  std::vector<int> w, h;

  void build(const std::vector<ScreenPoint>& pts, int w0, int h0) {
    levels.assign(1, std::vector<Node>(size_t(w0) * size_t(h0)));
    w.assign(1, w0);
    h.assign(1, h0);
    for (size_t k = 0; k < pts.size(); ++k) {
      const ScreenPoint& sp = pts[k];
      if (!(sp.area > 0.f)) continue;
      Node& nd = levels[0][k];
      nd.box.expand(sp.p);
      nd.area = sp.area;
      nd.ap = sp.p * sp.area;
      nd.an = sp.n * sp.area;
    }
    while (w.back() > 1 || h.back() > 1) {
      const int cw = w.back(), ch = h.back(), pw = (cw + 1) / 2, ph = (ch + 1) / 2;
      std::vector<Node> up(size_t(pw) * size_t(ph));
      const std::vector<Node>& lo = levels.back();
      for (int y = 0; y < ch; ++y)
        for (int x = 0; x < cw; ++x) {
          const Node& c = lo[size_t(y) * size_t(cw) + size_t(x)];
          if (!(c.area > 0.f)) continue;
          Node& u = up[size_t(y / 2) * size_t(pw) + size_t(x / 2)];
          u.box.expand(c.box);
          u.area += c.area;
          u.ap += c.ap;
          u.an += c.an;
        }
      levels.push_back(std::move(up));
      w.push_back(pw);
      h.push_back(ph);
    }
  }

  // Area-weighted radiance sums for the next application of T_r.
  void set_values(const std::vector<RGB>& v) {
    for (size_t k = 0; k < v.size(); ++k) levels[0][k].av = v[k] * levels[0][k].area;
    for (size_t l = 1; l < levels.size(); ++l) {
      for (Node& u : levels[l]) u.av = RGB(0.f);
      const int cw = w[l - 1], pw = w[l];
      for (int y = 0; y < h[l - 1]; ++y)
        for (int x = 0; x < cw; ++x)
          levels[l][size_t(y / 2) * size_t(pw) + size_t(x / 2)].av += levels[l - 1][size_t(y) * size_t(cw) + size_t(x)].av;
    }
  }
};

// Pixels closer than this many footprint sizes (sqrt(area)) are integrated over their footprint.
constexpr float kPatchRange = 4.f;

float box_distance(const AABB& b, const Vec3& p) {
  Vec3 d = vmax(vmax(b.lo - p, p - b.hi), Vec3(0.f, 0.f, 0.f));
  return length(d);
}

// f_x G_r(x, y) A_y L_y for a point (or group) y of area `area` with area-weighted radiance av.
// G uses the point-to-disk form of the geometry term, cos_x cos_y / (d^2 + A/pi) (Wallace et al.
// 1989's disk form factor): a pixel stands for a patch of area A, not a point, so the pair term
// stays bounded where two surfaces meet (the plain point rule gives G A ~ A / d^2, a splotch,
// for the pixel pairs straddling an edge).
RGB residual_term(const Receiver& r, const Vec3& py, const Vec3& ny, float area, const RGB& av, float b) {
  Vec3 d = py - r.si.p;
  float dist2 = length_squared(d);
  if (!(dist2 > 0.f)) return RGB(0.f);
  Vec3 w = d / std::sqrt(dist2);
  float cos_y = -dot(ny, w);  // y sends from its camera-facing side only
  if (cos_y <= 0.f) return RGB(0.f);
  float cos_x;
  RGB f = receiver_f(r, w, cos_x);
  if (f.is_black()) return RGB(0.f);
  float g = cos_x * cos_y / (dist2 + area * kInvPi);
  if (g <= b) return RGB(0.f);
  return f * av * (g - b);
}

// The integral of cos_x cos_y / d^2 over the parallelogram c +- e1/2 +- e2/2, clipped to the
// half-space in front of x (normal nx): pi times the point-to-polygon form factor, by Lambert's
// formula (1/2) sum_i beta_i nx . Gamma_i over the polygon's edges.
float patch_geometry(const Vec3& x, const Vec3& nx, const Vec3& c, const Vec3& e1, const Vec3& e2) {
  const Vec3 q = c - x;
  const Vec3 v[4] = {q - e1 * 0.5f - e2 * 0.5f, q + e1 * 0.5f - e2 * 0.5f, q + e1 * 0.5f + e2 * 0.5f,
                     q - e1 * 0.5f + e2 * 0.5f};
  Vec3 clip[8];
  int m = 0;
  for (int i = 0; i < 4; ++i) {  // Sutherland-Hodgman against dot(nx, v) >= 0
    const Vec3 &a = v[i], &b = v[(i + 1) % 4];
    float da = dot(nx, a), db = dot(nx, b);
    if (da >= 0.f) clip[m++] = a;
    if ((da >= 0.f) != (db >= 0.f)) clip[m++] = a + (b - a) * (da / (da - db));
  }
  if (m < 3) return 0.f;
  float sum = 0.f;
  for (int i = 0; i < m; ++i) {
    float la = length(clip[i]), lb = length(clip[(i + 1) % m]);
    if (!(la > 0.f) || !(lb > 0.f)) continue;
    Vec3 ua = clip[i] / la, ub = clip[(i + 1) % m] / lb;
    Vec3 cr = cross(ua, ub);
    float lc = length(cr);
    if (!(lc > 1e-12f)) continue;
    sum += std::atan2(lc, dot(ua, ub)) * dot(nx, cr / lc);
  }
  return 0.5f * std::abs(sum);
}

// The pair term for pixel y with a footprint parallelogram, near x: f_x L_y max(0, ∫G dA - b A)
// (G_r >= G - b, with equality where G > b over the whole footprint, which holds this close).
RGB residual_patch(const Receiver& r, const ScreenPoint& y, const RGB& av, float b) {
  Vec3 d = y.p - r.si.p;
  float dist2 = length_squared(d);
  if (!(dist2 > 0.f) || dot(y.n, d) >= 0.f) return RGB(0.f);  // x behind y's lit side
  float cos_x;
  RGB f = receiver_f(r, d / std::sqrt(dist2), cos_x);
  if (f.is_black()) return RGB(0.f);
  const Vec3 nx = r.wo.z >= 0.f ? r.si.ns() : -r.si.ns();
  float g_area = patch_geometry(r.si.p, nx, y.p, y.e1, y.e2);
  float res = g_area - b * y.area;
  if (res <= 0.f) return RGB(0.f);
  return f * av * (res / y.area);
}

}  // namespace

std::vector<RGB> screen_space_compensation(const std::vector<const Receiver*>& receivers,
                                           const std::vector<ScreenPoint>& points, int w, int h,
                                           const ScreenSpaceOptions& o, ScreenSpaceCounts& counts) {
  const size_t n = size_t(w) * size_t(h);
  std::vector<RGB> total(n);
  if (!(o.g_bound < kInfinity) || o.iterations <= 0 || n == 0) return total;
  Pyramid pyr;
  pyr.build(points, w, h);
  const float b = o.g_bound, r_max = 1.f / std::sqrt(b);  // G <= 1/d^2: G_r = 0 beyond r_max
  std::vector<RGB> value(n), next(n);
  for (size_t k = 0; k < n; ++k) value[k] = points[k].source;
  std::atomic<uint64_t> pairs{0}, groups{0};
  for (int it = 0; it < o.iterations; ++it) {
    pyr.set_values(value);
    parallel_for(size_t(h), 1, [&](size_t y0, size_t y1) {
      struct Item {
        int level, x, y;
      };
      std::vector<Item> stack;
      uint64_t np = 0, ng = 0;
      for (size_t py = y0; py < y1; ++py)
        for (int px = 0; px < w; ++px) {
          const size_t self = py * size_t(w) + size_t(px);
          next[self] = RGB(0.f);
          const Receiver* r = receivers[self];
          if (!r) continue;
          RGB sum;
          stack.clear();
          stack.push_back({int(pyr.levels.size()) - 1, 0, 0});
          while (!stack.empty()) {
            Item item = stack.back();
            stack.pop_back();
            const Node& nd = pyr.levels[size_t(item.level)][size_t(item.y) * size_t(pyr.w[size_t(item.level)]) + size_t(item.x)];
            if (!(nd.area > 0.f) || box_distance(nd.box, r->si.p) >= r_max) continue;
            if (item.level == 0) {
              const size_t k = size_t(item.y) * size_t(w) + size_t(item.x);
              if (k == self) continue;  // no self-transport
              ++np;
              const ScreenPoint& y = points[k];
              const bool patch = length_squared(cross(y.e1, y.e2)) > 0.f &&
                                 length_squared(y.p - r->si.p) < kPatchRange * kPatchRange * y.area;
              sum += patch ? residual_patch(*r, y, nd.av, b) : residual_term(*r, y.p, y.n, nd.area, nd.av, b);
              continue;
            }
            Vec3 c = nd.ap / nd.area;
            float normal_coherence = length(nd.an) / nd.area;
            float dist = length(c - r->si.p);
            if (length(nd.box.extent()) < o.open_ratio * dist && normal_coherence > 0.9f) {
              ++ng;
              // A far group as one point (no disk term: its area is small against d^2).
              sum += residual_term(*r, c, nd.an / length(nd.an), 0.f, nd.av, b);
              continue;
            }
            for (int dy = 0; dy < 2; ++dy)
              for (int dx = 0; dx < 2; ++dx) {
                int cx = item.x * 2 + dx, cy = item.y * 2 + dy;
                if (cx < pyr.w[size_t(item.level) - 1] && cy < pyr.h[size_t(item.level) - 1])
                  stack.push_back({item.level - 1, cx, cy});
              }
          }
          next[self] = sum;
        }
      pairs.fetch_add(np, std::memory_order_relaxed);
      groups.fetch_add(ng, std::memory_order_relaxed);
    });
    for (size_t k = 0; k < n; ++k) total[k] += next[k];
    value.swap(next);
  }
  counts.pair_evals += pairs.load();
  counts.group_evals += groups.load();
  return total;
}

namespace {

// Screen-space compensation over the image grid: the pixels seen directly become the sources
// (ScreenPoint) of the T_r series, each with its footprint on its tangent plane.
class ScreenSpaceStage final : public Compensation {
 public:
  explicit ScreenSpaceStage(int iterations) : iterations_(iterations) {}
  CompensationScope scope() const override { return CompensationScope::Image; }
  void prepare(const Scene&, const VPLKernel& kernel, bool direct_as_vpls) override {
    g_bound_ = kernel.bounds().g_bound;
    direct_as_vpls_ = direct_as_vpls;
  }
  void compensate_image(const Scene& scene, const ImageGrid& grid, const std::vector<RGB>& vpl_light, const VPLSet&,
                        const VPLKernel&, const VPLEvaluator&, uint64_t sample_seed, std::vector<RGB>& out,
                        RenderStats& stats) override {
    const int w = grid.width, h = grid.height;
    const size_t n = grid.size();
    std::vector<const Receiver*> rec(n, nullptr);
    std::vector<ScreenPoint> points(n);
    const Vec3 eye = scene.camera.position();
    parallel_for(size_t(h), 1, [&](size_t y0, size_t y1) {
      LocalCounts lc;
      for (size_t p = y0 * size_t(w); p < y1 * size_t(w); ++p) {
        if (!grid.valid[p]) continue;
        const Receiver& r = grid.receivers[p];
        rec[p] = &r;
        // A source only where the camera sees the receiver directly: through delta bounces
        // the pixel's footprint is not the surface's.
        const Ray& ray = grid.rays[p];
        const Vec3 hit = ray.o + ray.d * r.si.t;
        if (length(hit - r.si.p) > 1e-3f * (1.f + r.si.t)) continue;
        const Vec2 fp = grid.film[p];
        // The pixel's footprint: the rays through its edge midpoints met with the tangent plane.
        auto on_plane = [&](float dx, float dy) {
          Ray q = scene.camera.generate_ray(Vec2(fp.x + dx, fp.y + dy), Vec2(0.5f, 0.5f));
          return q.o + q.d * (dot(r.si.p - q.o, r.si.ng) / dot(q.d, r.si.ng));
        };
        Ray rx = scene.camera.generate_ray(Vec2(fp.x + 1.f, fp.y), Vec2(0.5f, 0.5f));
        Ray ry = scene.camera.generate_ray(Vec2(fp.x, fp.y + 1.f), Vec2(0.5f, 0.5f));
        Ray rc = scene.camera.generate_ray(fp, Vec2(0.5f, 0.5f));
        const float omega = std::abs(dot(cross(rx.d - rc.d, ry.d - rc.d), rc.d));  // pixel solid angle
        Sampler src_sampler(hash_combine(sample_seed, p), 1);
        ScreenPoint& sp = points[p];
        sp.p = r.si.p;
        sp.n = r.wo.z >= 0.f ? r.si.ns() : -r.si.ns();
        sp.area = screen_pixel_area(eye, r.si.p, r.si.ng, omega);  // |cos| clamped at grazing angles
        sp.e1 = on_plane(0.5f, 0.f) - on_plane(-0.5f, 0.f);
        sp.e2 = on_plane(0.f, 0.5f) - on_plane(0.f, -0.5f);
        const float par = length(cross(sp.e1, sp.e2));
        if (std::isfinite(par) && par > 0.f && sp.area > 0.f) {
          const float k = std::sqrt(std::min(1.f, sp.area / par));  // the same clamp on the footprint
          sp.e1 = sp.e1 * k;
          sp.e2 = sp.e2 * k;
          sp.area = par * k * k;
        } else {
          sp.e1 = sp.e2 = Vec3(0.f, 0.f, 0.f);  // no footprint: the disk rule
        }
        sp.source = bounded_source(scene, r.si, r, vpl_light[p], direct_as_vpls_, src_sampler, lc);
      }
      lc.flush(stats);
    });
    ScreenSpaceOptions o;
    o.g_bound = g_bound_;
    o.iterations = iterations_;
    ScreenSpaceCounts c;
    out = screen_space_compensation(rec, points, w, h, o, c);
    stats.values["ss_pair_evals"] += double(c.pair_evals);
    stats.values["ss_group_evals"] += double(c.group_evals);
  }
  std::string incompatibility(const StagePipeline& p) const override { return bound_restoring_incompatibility(p, false, true); }
  std::string to_string() const override { return fmt::format("screen-space compensation ({} iterations)", iterations_); }

 private:
  int iterations_;
  float g_bound_ = kInfinity;
  bool direct_as_vpls_ = false;
};

}  // namespace

std::vector<StageParam> screen_space_params() {
  return {{"ss_iterations", fmt::format("{}", ScreenSpaceOptions{}.iterations), "terms of the T_r series gathered over the screen"}};
}

std::unique_ptr<Compensation> create_screen_space_compensation(const ParamSet& p) {
  const int it = p.get_int("ss_iterations", ScreenSpaceOptions{}.iterations);
  if (it < 1 || it > 16) fail("{}: parameter 'ss_iterations' = {} must be in [1, 16]", p.origin("ss_iterations"), it);
  return std::make_unique<ScreenSpaceStage>(it);
}

}  // namespace ml
