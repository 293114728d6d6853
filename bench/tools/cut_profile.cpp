// What Lightcuts' final cuts are made of (issue: Lightcuts): for the receivers at the pixel
// centres of a small image, the average cut by receiver material, split into single lights and
// clusters of each kind, with the percentiles of the cut size. The numbers behind
// bench/RESULTS.md's cut-size analyses.
//   manylight_cut_profile SCENE [VPLS=100000] [MAX_CUT=100000] [CLAMPING=0.05] [WIDTH=64] [HEIGHT=36]
// VPLs: the benchmark's random walk (direct light as VPLs, seed 17). Directional clusters
// "below" hold only directions under the horizon of a y-up scene (light travelling upward).
// MANYLIGHT_CUT_TIGHTNESS=1 adds how loose the bounds are, by cluster kind and receiver
// material: each final cluster's bound over the sum of its lights' own bounds (what clustering
// loses) and that sum over their unshadowed kernel values (what the per-light bound loses).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/loaders.h"
#include "manylight/evaluate/lightcut_bounds.h"
#include "manylight/evaluate/lightcuts.h"
#include "manylight/generate/random_walk.h"
#include "manylight/kernel/point_vpl.h"
#include "manylight/pixel_receiver.h"

using namespace ml;

namespace {

struct Row {
  double receivers = 0, cut = 0, leaves = 0, omni_glossy = 0, omni = 0, oriented = 0, directional = 0, below = 0, rays = 0;
};

double arg(int argc, char** argv, int i, double def) { return argc > i ? std::stod(argv[i]) : def; }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCENE [VPLS] [MAX_CUT] [CLAMPING] [WIDTH] [HEIGHT]\n", argv[0]);
    return 2;
  }
  try {
    Scene s = load_scene(argv[1]);
    s.film.width = int(arg(argc, argv, 5, 64));
    s.film.height = int(arg(argc, argv, 6, 36));
    s.build();
    RandomWalkOptions o;
    o.target_vpls = size_t(arg(argc, argv, 2, 100000));
    o.direct_as_vpls = true;
    o.seed = 17;
    uint64_t rays = 0;
    const VPLSet set = generate_random_walk_vpls(s, o, rays);
    const float clamping = float(arg(argc, argv, 4, 0.05));
    const float dmin = clamping * s.bounding_radius();
    PointVPLKernel kernel(clamping > 0.f ? 1.f / (dmin * dmin) : kInfinity, kInfinity);
    kernel.prepare(s, set);
    LightcutsOptions lo;
    lo.max_cut = int(arg(argc, argv, 3, 100000));
    LightcutsEvaluator lc(lo);
    lc.prepare(s, set);
    const LightTree& t = lc.tree();
    std::printf("%s\n\n", t.stats().to_string().c_str());

    // Bound tightness by cluster kind (MANYLIGHT_CUT_TIGHTNESS=1): for every cluster in the final
    // cuts, its bound, the sum of its lights' own bounds and the sum of their unshadowed values.
    const bool tightness = std::getenv("MANYLIGHT_CUT_TIGHTNESS") != nullptr;
    // lobe / lambert: a glossy node's weight split (glossy_node_weight), summed over its clusters.
    // own_weights: each light's own (glossy) weight toward the receiver times the cluster's
    // geometric and material bounds, summed: between the sum of light bounds and the cluster
    // bound, it splits their ratio into geometry/material and weight (lobe band) parts.
    struct Tight { double bound = 0, leaf_bounds = 0, value = 0, count = 0, lobe = 0, lambert = 0, own_weights = 0; };
    std::map<std::string, Tight> tight;
    std::map<std::string, Row> rows;
    std::vector<double> sizes;
    for (int y = 0; y < s.film.height; ++y)
      for (int x = 0; x < s.film.width; ++x) {
        Receiver r;
        if (!pixel_centre_receiver(s, x, y, r)) continue;
        ShadeCounts c;
        CutResult res;
        lc.shade_cut(s, r, set, kernel, c, &res, nullptr);
        Row& row = rows[r.si.bsdf->to_string().substr(0, 32)];
        row.receivers += 1;
        row.rays += double(c.shadow_rays);
        sizes.push_back(double(std::count_if(res.cut.begin(), res.cut.end(), [](const CutRecord& cr) { return !cr.culled; })));
        for (const CutRecord& cr : res.cut) {
          if (cr.culled) continue;  // a blocked sky cluster, recorded for reconstruction cuts only
          row.cut += 1;
          if (t.is_leaf(cr.node)) {
            row.leaves += 1;
            continue;
          }
          if (tightness) {
            const ReceiverBounds rb = make_receiver_bounds(s, r, kernel);
            const bool glossy = t.kind(cr.node) == LightTreeKind::Omni && t.has_mirror_cones() &&
                                t.mirror_cone(cr.node).cos_half > -1.f;
            const std::string key = std::string(to_string(t.kind(cr.node))) + (glossy ? " glossy" : "") + " <- " +
                                    (r.si.bsdf->is_lambertian() ? std::string("lambertian") : r.si.bsdf->to_string().substr(0, 24));
            Tight& tt = tight[key];
            tt.count += 1;
            tt.bound += cluster_bound(rb, t, cr.node);
            float cos_node = 1.f;
            const float g_node = geometric_bound(t, cr.node, rb.x, 0.f, rb.spheres, &cos_node);
            const float f_node = material_bound(rb, t, cr.node).f_cos;
            if (glossy) {
              const float lam = t.mirror_cone(cr.node).lambert * cos_node;
              const float both = glossy_weight(t, cr.node, rb.x, rb.spheres, cos_node);
              tt.lambert += std::min(double(lam), double(both));
              tt.lobe += std::max(0.0, double(both) / double(kBoundSlack) - double(lam));
            }
            for (uint32_t i = cr.node; i < t.subtree_end(cr.node); ++i) {
              if (!t.is_leaf(i)) continue;
              tt.leaf_bounds += cluster_bound(rb, t, i);
              if (glossy) {
                float cos_i = 1.f;
                geometric_bound(t, i, rb.x, 0.f, rb.spheres, &cos_i);
                tt.own_weights += double(glossy_weight(t, i, rb.x, rb.spheres, cos_i)) * double(g_node) * double(f_node);
              }
              tt.value += kernel.eval_index(s, r, set, t.rep(i)).value.luminance();
            }
          }
          switch (t.kind(cr.node)) {
            case LightTreeKind::Omni:
              (t.has_mirror_cones() && t.mirror_cone(cr.node).cos_half > -1.f ? row.omni_glossy : row.omni) += 1;
              break;
            case LightTreeKind::Oriented: row.oriented += 1; break;
            case LightTreeKind::Directional:
              row.directional += 1;
              if (t.hi(cr.node).y < 0.f) row.below += 1;
              break;
          }
        }
      }
    std::printf("| receiver BSDF | receivers | avg cut | single lights | glossy omni clusters | other omni | "
                "oriented | directional (below) | shadow rays |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    Row all;
    for (const auto& [name, row] : rows) {
      const double n = row.receivers;
      std::printf("| `%s` | %.0f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f (%.1f) | %.1f |\n", name.c_str(), n,
                  row.cut / n, row.leaves / n, row.omni_glossy / n, row.omni / n, row.oriented / n, row.directional / n,
                  row.below / n, row.rays / n);
      all.receivers += n, all.cut += row.cut;
    }
    if (tightness) {
      std::printf("\n| clusters <- receivers | clusters | bound / sum of light bounds | sum of light bounds / "
                  "unshadowed value | lobe share of the glossy weight | bound / own weights x cluster G M |\n"
                  "|---|---:|---:|---:|---:|---:|\n");
      for (const auto& [key, tt] : tight) {
        std::printf("| %s | %.0f | %.2f | %.2f |", key.c_str(), tt.count, tt.bound / tt.leaf_bounds,
                    tt.leaf_bounds / tt.value);
        if (tt.lobe + tt.lambert > 0)
          std::printf(" %.2f | %.2f |\n", tt.lobe / (tt.lobe + tt.lambert), tt.bound / tt.own_weights);
        else
          std::printf(" - | - |\n");
      }
    }
    if (sizes.empty()) fail("no receiver in {}", argv[1]);
    std::sort(sizes.begin(), sizes.end());
    std::printf("\nall: %.0f receivers, average cut %.1f; percentiles", all.receivers, all.cut / all.receivers);
    for (double q : {0.1, 0.5, 0.9, 0.99}) std::printf(" p%.0f %.0f", q * 100, sizes[size_t(q * double(sizes.size() - 1))]);
    std::printf("\n");
  } catch (const Error& e) {
    std::fprintf(stderr, "manylight_cut_profile: %s\n", e.what());
    return 1;
  }
  return 0;
}
