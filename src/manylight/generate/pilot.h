// Camera receivers for the generators that place VPLs by what the camera sees (§4.2): a small
// jittered grid of camera rays, each followed through delta bounces to its first surface with
// a non-delta lobe, and the image contribution of a VPL estimated at them (visibility included).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "manylight/vpl.h"
#include "render/receiver.h"
#include "scene/scene.h"

namespace ml {

struct PilotReceiver {
  Receiver r;
  float weight = 0;  // luminance of the camera path's throughput over the number of camera rays
};

// About `count` camera rays on a jittered grid of the scene's film (deterministic in seed);
// rays that leave the scene or end on delta surfaces give no receiver. `rays`: rays traced.
std::vector<PilotReceiver> trace_pilot_receivers(const Scene& scene, int count, uint64_t seed, int max_depth,
                                                 uint64_t& rays);

// How many camera rays trace_pilot_receivers(scene, count, ...) traces (its grid: about count).
int pilot_camera_rays(const Scene& scene, int count);

// The VPL's contribution to the image, estimated from the receivers: Σ_k w_k lum(Φ f_y G_b f_x V)
// with the point kernel's G bounded by g_bound (default: unbounded) (Georgiev & Slusallek 2010,
// §4.2.1: Φ_i). One shadow ray per receiver the VPL reaches; `rays` counts them.
float pilot_contribution(const Scene& scene, std::span<const PilotReceiver> receivers, const VPL& vpl,
                         uint64_t& rays, float g_bound = kInfinity);

}  // namespace ml
