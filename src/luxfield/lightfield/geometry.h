// The two-plane geometry of a measured light field (docs/METHOD.md section 1), in the luminaire
// frame: z is the emission axis, x right, y up, z = 0 the luminaire's front reference plane.
// The sampling plane S is z = zS > 0, the measurement plane M is z = zS + d.
//
// Views: an Nu x Nv grid of filter centres on S, view (m, n) at
//   u_m = centre.x + (m - (Nu - 1) / 2) du,   v_n = centre.y + (n - (Nv - 1) / 2) dv.
// Each view has a W x H window of pixels (pitch ds x dt) on M. All windows sit on one global
// M pixel grid of GW x GH pixels centred on mCentre; view (m, n)'s window starts at global
// pixel (offsetS(m), offsetT(n)), which grows by (sw, sh) pixels per grid step.
// Indices: m, k and the global column K grow with x (u, s); n, j and the global row J grow
// with y (v, t): j = 0 is the bottom row of a window. (Images on disk have row 0 at the top;
// the file format flips.)
#pragma once

#include <string>
#include <vector>

#include "luxfield/util/math.h"

namespace luxfield {

struct LightFieldGeometry {
  double zS = 0.02;  // metres from the front reference plane to S
  double d = 0.035;  // metres from S to M
  int Nu = 1, Nv = 1;
  double du = 1e-3, dv = 1e-3;  // filter spacing on S (metres)
  Vec2 centre{0, 0};            // centre of the view grid on S
  int W = 1, H = 1;             // window pixels per view
  double ds = 1e-4, dt = 1e-4;  // pixel pitch on M (metres)
  int sw = 0, sh = 0;           // window shift per grid step, pixels
  Vec2 mCentre{0, 0};           // centre of the global M grid

  // Checks every value (finite, positive, sizes within limits); fails with the field's name.
  void validate() const;

  double uView(int m) const { return centre.x + (m - 0.5 * (Nu - 1)) * du; }
  double vView(int n) const { return centre.y + (n - 0.5 * (Nv - 1)) * dv; }
  int globalWidth() const { return W + (Nu - 1) * std::abs(sw); }
  int globalHeight() const { return H + (Nv - 1) * std::abs(sh); }
  int offsetS(int m) const { return sw >= 0 ? m * sw : (Nu - 1 - m) * -sw; }
  int offsetT(int n) const { return sh >= 0 ? n * sh : (Nv - 1 - n) * -sh; }
  double s0() const { return mCentre.x - 0.5 * globalWidth() * ds; }   // left edge of global M
  double t0() const { return mCentre.y - 0.5 * globalHeight() * dt; }  // bottom edge
  size_t viewCount() const { return static_cast<size_t>(Nu) * static_cast<size_t>(Nv); }
  size_t pixelsPerView() const { return static_cast<size_t>(W) * static_cast<size_t>(H); }
};

// The window shift per grid step for a window that moves with the filter (Setups A and B):
// gridStep / pixelPitch, which must be an integer. Otherwise fails with a message naming the
// pitches and grid steps that would make it one. `axis` is "s" or "t" for the message.
int movingWindowShift(double gridStep, double pixelPitch, const std::string& axis);
// Both shifts of the moving window (sw along s, sh along t) from the grid step and the pitch.
void setMovingWindow(LightFieldGeometry& g);

// The pixel pitch along each axis made a whole fraction of the grid step (du / n, n the nearest
// whole number of pixels per step, at least 1), so the window can move by whole pixels. `keep`
// says what stays: the pixel count (the window's size follows; the simulator's --snap-pitch) or
// the window's size (the count follows; processing a capture at another pitch). Returns one line
// per axis that changed, for the notes.
enum class SnapKeeps { Pixels, Window };
std::vector<std::string> snapPitchToGridStep(LightFieldGeometry& g, SnapKeeps keep);

// A ray in the luminaire frame (origin o, direction w with w.z > 0) in two-plane coordinates.
struct TwoPlaneRay {
  double u, v, s, t;
};
TwoPlaneRay toTwoPlane(const LightFieldGeometry& g, Vec3 o, Vec3 w);

}  // namespace luxfield
