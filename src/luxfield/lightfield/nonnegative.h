// The non-negative light field that every consumer reads by default (docs/METHOD.md section 3.1).
//
// A measurement through the dual filters has negative coefficients: the dual's ringing next to
// sharp edges and the negative lobes' share of light where the truth is dark, sensor and Monte
// Carlo noise. Because phi >= 0, non-negative coefficients make the radiance non-negative
// everywhere, and with it every projection, far field and photon (equal-power photons, no clamp).
//
// The negative light is moved, not removed: each negative coefficient becomes 0 and its amount is
// taken from the nearest coefficients that hold light, every one of them giving the same fraction
// of its own (none below 0). "Nearest" is by a stencil of eight moves, each one coefficient far,
// chosen by how far it shifts light on a plane at distance D beyond S (r = D / d): a move of du on
// S and ds' on M shifts it by |du + (ds' - du) r|, so
//   - the same window pixel of the neighbouring view (ds' = du, the same direction): shifts it by
//     du on every plane, little against the beam far away;
//   - that view one pixel back towards the same absolute pixel (ds' = du - ds): shifts it by
//     |du - ds r|, nothing at r = sw (a few d), where the first is the most visible.
// (The neighbouring pixel of the same view, du = 0, shifts it by ds r: measured worse, left out.)
// The search goes out ring by ring over the stencil's graph (up to kMaxTransportSteps moves) until
// the deficit is covered; in a fixed order, so the result is reproducible. The sum of each channel
// is kept exactly (negative light that finds no light in reach is dropped and the channel scaled
// back onto its sum), so the Eq. 10 flux is the measured one. Coefficients far from any negative
// one are unchanged.
//
// docs/METHOD.md section 3.1 compares this with the per-pixel Gram-metric projection, the 4D L2
// projection onto the non-negative coefficients and the clamp, against the luminaires' truth.
#pragma once

#include <vector>

#include "luxfield/lightfield/lightfield.h"

namespace luxfield {

inline constexpr int kStencilSize = 8;
inline constexpr int kMaxTransportSteps = 4;

struct NonNegativeStats {
  size_t coefficients = 0;          // all of them, every channel
  size_t negativeCoefficients = 0;  // measured < 0
  double movedFlux = 0;      // negative light moved, relative to the sum (mean over channels)
  double unreachedFlux = 0;  // of it, what found no light in reach (largest channel)
  double mostNegative = 0;   // the most negative coefficient over the largest |coefficient|
  int farthest = 0;          // the most moves a deficit went
  double seconds = 0;
};

// The non-negative coefficients of a light field (the layout of LightField's views), in parallel.
std::vector<float> nonNegativeCoefficients(const LightField& lf, NonNegativeStats* stats = nullptr);

// The light field with those coefficients (same geometry, info and storage kind; info.coefficients
// = NonNegative). A field without negative coefficients (measured or derived) is returned as it is.
LightField makeNonNegative(const LightField& lf, NonNegativeStats* stats = nullptr);

// The field a consumer reads for a reconstruction: the non-negative one for NonNegative, the
// measured one as it is for Clamped and Signed (their consumers clamp, or not).
LightField fieldFor(LightField measured, FieldReconstruction r, NonNegativeStats* stats = nullptr);

}  // namespace luxfield
