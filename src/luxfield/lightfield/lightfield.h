// A measured light field: the geometry, one RGB image E_mn per view on M, the basis it is
// reconstructed in, and what is known about where it came from.
//
// Units. Filters are transmittances phiDual((u - u_m) / du) phiDual((v - v_n) / dv): numbers,
// with biorthogonality in grid units. In metres the filter and the basis integrate to
//   integral phiDual_m(u) phi_i(u) du = du delta_mi,
// so a light field L = R^4 / d^2 sum_ij phi_ij(u, v) l_ij(s, t) (Eq. 6) measures as
//   E_mn(s, t) = integral cos^2 / R^2 phiDual_mn L du dv = du dv l_mn(s, t)         (Eq. 7)
// and is reconstructed exactly (Eq. 8) as
//   L(u, v, s, t) = R^4 / (d^2 du dv) sum_mn phi_mn(u, v) E_mn(s, t).
// E is irradiance on M (W/m^2 when the unit is radiometric), L radiance (W/(m^2 sr)).
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

#include "luxfield/basis/dual.h"
#include "luxfield/image/color.h"
#include "luxfield/lightfield/geometry.h"
#include "luxfield/lightfield/storage.h"

namespace luxfield {

// The filter a light field was measured through (docs/METHOD.md): the basis's dual (printed
// as a positive and a negative slide), an open square one grid step wide, or a point.
enum class Prefilter { Dual, Box, Pinhole };
std::string toString(Prefilter p);
Prefilter parsePrefilter(const std::string& s);  // "dual", "box", "pinhole"

// What a light field's coefficients are: the measurement itself (signed: the dual's ringing and
// noise make some negative), or the non-negative ones derived from it (nonnegative.h).
enum class Coefficients { Measured, NonNegative };
std::string toString(Coefficients c);
Coefficients parseCoefficients(const std::string& s);  // "measured", "nonnegative"

// Which field a consumer reads (docs/METHOD.md section 3.1, `--reconstruction`):
//   NonNegative (default): the non-negative, flux-conserving coefficients (nonnegative.h); every
//     consumer (projection, radiance, photons, rays, far field, renders) reads the same field,
//     nothing is clamped, photons carry equal power.
//   Clamped (the paper): the measured coefficients, each consumer clamping after its own
//     reconstruction (radiance at 0 for photons and the path tracer, scaled to the Eq. 10 flux;
//     irradiance at 0 for projections).
//   Signed: the measured coefficients as they are (projections keep negative irradiance); no
//     photons can carry it.
enum class FieldReconstruction { NonNegative, Clamped, Signed };
std::string toString(FieldReconstruction r);
FieldReconstruction parseFieldReconstruction(
    const std::string& s);  // "nonnegative", "clamped", "signed"

struct LightFieldInfo {
  Coefficients coefficients = Coefficients::Measured;
  std::string basis = "bellq";
  DualSpec dualSpec;  // the dual the filters were made from (provenance)
  Prefilter prefilter = Prefilter::Dual;
  std::array<std::string, 3> channels{"R", "G", "B"};
  std::string unit = "W/m^2";  // of E on M; radiance is this per steradian
  double absoluteScale = 1;    // multiply E by this for absolute units (1 when already absolute)
  nlohmann::json provenance = nlohmann::json::object();
  std::string description;
};

enum class Reconstruction { Exact, Approximate };
std::string toString(Reconstruction r);
Reconstruction parseReconstruction(const std::string& s);  // "exact", "approx"

class LightField {
 public:
  // views: Nu * Nv * W * H * 3 floats, view-major (view index n * Nu + m), then j (bottom row
  // first), then k, then channel.
  LightField(LightFieldGeometry g, LightFieldInfo info, const std::vector<float>& views,
             StorageKind storage = StorageKind::Float32);

  const LightFieldGeometry& geometry() const { return g_; }
  const LightFieldInfo& info() const { return info_; }
  const BasisPair& basis() const { return basis_; }
  StorageKind storageKind() const { return store_.kind(); }
  size_t memoryBytes() const { return store_.bytes(); }

  // E_mn at window pixel (k, j), j from the bottom.
  Color E(int m, int n, int k, int j) const { return store_.get(index(m, n, k, j)); }
  // The same by the coefficient's index in the layout of the constructor's views (index()).
  Color coefficient(size_t i) const { return store_.get(i); }
  size_t index(int m, int n, int k, int j) const {
    return ((static_cast<size_t>(n) * static_cast<size_t>(g_.Nu) + static_cast<size_t>(m)) *
                static_cast<size_t>(g_.H) +
            static_cast<size_t>(j)) *
               static_cast<size_t>(g_.W) +
           static_cast<size_t>(k);
  }
  // Where E_mn(k, j) is stored (to prefetch it).
  const void* address(int m, int n, int k, int j) const {
    return store_.address(index(m, n, k, j));
  }
  const void* address(size_t i) const { return store_.address(i); }
  std::vector<float> viewData() const { return store_.toFloat(); }
  // The stored coefficients themselves (the layout of the constructor's views) for float32
  // storage, without a copy; nullptr for other storage.
  const float* floatData() const {
    return store_.kind() == StorageKind::Float32 ? store_.floatData() : nullptr;
  }
  // The same for half storage: the halves (E = half * halfScale()); nullptr for other storage.
  const uint16_t* halfData() const {
    return store_.kind() == StorageKind::Half ? store_.halfData() : nullptr;
  }
  double halfScale() const { return store_.halfScale(); }

  // Radiance along (u, v, s, t): Eq. 8 (exact) or Eq. 16 with the deconvolution of Eq. 15
  // (approximate). Unclamped: negative coefficients may give negative values.
  Color radianceUnclamped(const TwoPlaneRay& r, Reconstruction method) const;
  // The same, clamped at 0 (docs/METHOD.md section 3: clamp only after reconstruction).
  Color radiance(const TwoPlaneRay& r, Reconstruction method = Reconstruction::Exact) const;
  // A ray in the luminaire frame (w.z > 0).
  Color radiance(Vec3 origin, Vec3 direction, Reconstruction method = Reconstruction::Exact) const;

  // Eq. 10 in closed form: the geometric term cancels against Eq. 8's, leaving
  //   Phi = (integral phi)^2 sum_mn sum_kl E_mn[k, l] ds dt.
  Color totalFlux() const;

 private:
  LightFieldGeometry g_;
  LightFieldInfo info_;
  BasisPair basis_;
  PixelStore store_;
};

}  // namespace luxfield
