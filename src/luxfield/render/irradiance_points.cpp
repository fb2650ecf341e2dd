// Final gathering's points (docs/PHOTONS.md): precomputed irradiance at a random subset of the
// photons, each estimated from the photons outside the subset.
#include "luxfield/render/photonmap.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <mutex>
#include <queue>

#include "luxfield/render/pathtracer.h"
#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"

namespace luxfield {

IrradiancePoints::IrradiancePoints(const PhotonMaps& maps, size_t points, double globalShare,
                                   const DensityOptions& density)
    : lookup_(density) {
  // The nearest point on the same side, by 3D distance.
  lookup_.k = 1;
  lookup_.tangentPlane = false;
  const PhotonMap* const all[] = {&maps.direct, &maps.global, &maps.caustic};
  // The subsets: a share of the points from the global map, the rest from the direct and caustic
  // maps. The direct map's photons crowd into the lit patches, so points taken from all photons
  // alike leave the surfaces lit only indirectly with few, and a gather ray that hits one there
  // finds its nearest point in the light beside it (docs/PHOTONS.md: the cloister's dim regions
  // +20-30 % with 11 % of the points from the global map, its worst region 3.4 % -> 2.6 % with
  // half). At most a quarter of a map's photons are points, so the estimates keep 3/4 of them.
  constexpr double kMaxShare = 0.25;
  const size_t others = maps.direct.size() + maps.caustic.size(), global = maps.global.size();
  const double toGlobal = global == 0 ? 0 : others == 0 ? 1 : std::clamp(globalShare, 0.0, 1.0);
  auto share = [&](size_t photons, double want) {
    if (photons == 0) return 0.0;
    if (points == 0) return kMaxShare;
    return std::min(kMaxShare, want * static_cast<double>(points) / static_cast<double>(photons));
  };
  const double shareOthers = share(others, 1 - toGlobal), shareGlobal = share(global, toGlobal);
  const PhotonSubset subsets[3] = {PhotonSubset(shareOthers, 0x706f696e74730001ULL),
                                   PhotonSubset(shareGlobal, 0x706f696e74730002ULL),
                                   PhotonSubset(shareOthers, 0x706f696e74730003ULL)};
  std::vector<Photon> pts;
  size_t first[4] = {0, 0, 0, 0};  // map m's points: [first[m], first[m + 1])
  for (size_t m = 0; m < 3; ++m) {
    for (uint32_t i = 0; i < all[m]->size(); ++i)
      if (subsets[m].contains(i)) pts.push_back(all[m]->photon(i));
    first[m + 1] = pts.size();
  }
  // Each point's irradiance is that of the three maps' photons outside the subsets, searched
  // among them as in their union, the point's own map first: its photons are the ones close by,
  // so the search of the others starts from a small radius (in the cloister 2.6 s; the direct
  // map first, 7.7 s; building the union's tree instead, 3.8 s more).
  const size_t orders[3][3] = {{0, 1, 2}, {1, 0, 2}, {2, 0, 1}};
  for (size_t m = 0; m < 3; ++m) {
    const PhotonMap* const ordered[3] = {all[orders[m][0]], all[orders[m][1]], all[orders[m][2]]};
    const PhotonSubset leftOut[3] = {subsets[orders[m][0]], subsets[orders[m][1]],
                                     subsets[orders[m][2]]};
    parallelFor(
        static_cast<int64_t>(first[m]), static_cast<int64_t>(first[m + 1]),
        [&](int64_t i) {
          Photon& p = pts[static_cast<size_t>(i)];
          p.power = PhotonMap::irradianceWithout(ordered, leftOut, p.p, p.n, density);
          p.d = -p.n;  // one-sided lookups then require matching normals
        },
        256);
  }
  points_ = PhotonMap(std::move(pts));
}

Color IrradiancePoints::lookup(Vec3 x, Vec3 n) const {
  thread_local PhotonMap::Neighbours nb;
  points_.nearest(x, n, lookup_, nb);
  return nb.index.empty() ? Color{} : points_.power(nb.index[0]);
}

}  // namespace luxfield
