// The photon kd-tree (our balanced one, photons in median order) against nanoflann
// (a well-known kd-tree library, used here only for this comparison): build time and k = 64
// nearest-neighbour queries on 500k photons traced in a room, plain 3D distance, no side test;
// and final gathering's one-sided k = 1 lookups.
#include <benchmark/benchmark.h>

#include <nanoflann.hpp>

#include "luxfield/render/photonmap.h"
#include "luxfield/util/progress.h"

namespace luxfield {
namespace {

const std::vector<Photon>& photons() {
  static const std::vector<Photon> p = [] {
    setQuiet(true);
    const nlohmann::json j = {
        {"camera", {{"eye", {0.5, 0.5, 0.02}}, {"target", {0.5, 0.5, 1}}}},
        {"materials", {{"wall", {{"type", "diffuse"}, {"albedo", 0.6}}}}},
        {"shapes",
         {{{"type", "box"},
           {"min", {0, 0, 0}},
           {"max", {1, 1, 1}},
           {"inward", true},
           {"material", "wall"}},
          {{"type", "sphere"},
           {"centre", {0.5, 0.3, 0.5}},
           {"radius", 0.2},
           {"material", "wall"}}}},
        {"lights", {{{"type", "point"}, {"position", {0.3, 0.8, 0.5}}, {"power", 1}}}}};
    const auto scene = parseScene(j, ".", "bench");
    const PhotonMaps maps =
        tracePhotons(*scene, {.direct = 250000, .global = 250000, .caustic = 0}, 1);
    std::vector<Photon> all;
    for (const PhotonMap* m : {&maps.direct, &maps.global})
      for (size_t i = 0; i < m->size(); ++i) all.push_back(m->photon(i));
    return all;
  }();
  return p;
}

struct Cloud {
  const std::vector<Photon>& pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return pts[i].p[static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using NanoTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3>;

std::vector<Vec3> queries() {
  const std::vector<Photon>& p = photons();
  std::vector<Vec3> q;
  for (size_t i = 0; i < p.size(); i += 97) q.push_back(p[i].p);
  return q;
}

}  // namespace

static void BM_KdTreeBuildOurs(benchmark::State& state) {
  for (auto _ : state) {
    PhotonMap map(photons());
    benchmark::DoNotOptimize(map);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(photons().size()));
}
static void BM_KdTreeBuildNanoflann(benchmark::State& state) {
  const Cloud cloud{photons()};
  for (auto _ : state) {
    NanoTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree.buildIndex();
    benchmark::DoNotOptimize(tree.vAcc.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(photons().size()));
}
static void BM_KdTreeKnn64Ours(benchmark::State& state) {
  const PhotonMap map(photons());
  const std::vector<Vec3> q = queries();
  DensityOptions o;
  o.k = 64;
  o.maxRadius = 0.25;
  o.oneSided = false;
  o.tangentPlane = false;
  PhotonMap::Neighbours nb;
  for (auto _ : state)
    for (const Vec3& x : q) {
      map.nearest(x, {0, 1, 0}, o, nb);
      benchmark::DoNotOptimize(nb.radius2);
    }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(q.size()));
}
static void BM_KdTreeKnn64Nanoflann(benchmark::State& state) {
  const Cloud cloud{photons()};
  NanoTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  const std::vector<Vec3> q = queries();
  std::vector<size_t> idx(64);
  std::vector<double> d2(64);
  for (auto _ : state)
    for (const Vec3& x : q) {
      nanoflann::KNNResultSet<double> rs(64);
      rs.init(idx.data(), d2.data());
      const double p[3] = {x.x, x.y, x.z};
      tree.findNeighbors(rs, p, nanoflann::SearchParams());
      benchmark::DoNotOptimize(d2[63]);
    }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(q.size()));
}
// Final gathering's lookups: the nearest point on the query's side (k = 1, one-sided, 3D
// distance) among every 4th photon, as the irradiance precomputation keeps them (direction -n),
// queried at the other photons with their normals.
static void BM_KdTreeNearestOneOurs(benchmark::State& state) {
  std::vector<Photon> points;
  for (size_t i = 0; i < photons().size(); i += 4) {
    Photon p = photons()[i];
    p.d = -p.n;
    points.push_back(p);
  }
  const PhotonMap map(points);
  std::vector<std::pair<Vec3, Vec3>> q;
  for (size_t i = 1; i < photons().size(); i += 7) q.emplace_back(photons()[i].p, photons()[i].n);
  DensityOptions o;
  o.k = 1;
  o.tangentPlane = false;
  PhotonMap::Neighbours nb;
  for (auto _ : state)
    for (const auto& [x, n] : q) {
      map.nearest(x, n, o, nb);
      benchmark::DoNotOptimize(nb.radius2);
    }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(q.size()));
}
BENCHMARK(BM_KdTreeBuildOurs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KdTreeBuildNanoflann)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KdTreeKnn64Ours);
BENCHMARK(BM_KdTreeKnn64Nanoflann);
BENCHMARK(BM_KdTreeNearestOneOurs);

}  // namespace luxfield
