// Photon maps (docs/METHOD.md section 6): photons from all lights in proportion to their power
// (measured light fields through the constant-time emission sampler), stored in three maps:
//   direct:  first impacts from the lights (L D),
//   caustic: impacts after specular bounces only (L S+ D),
//   global:  impacts after at least one diffuse reflection (L D (S|D)* D).
// Density estimation over the k nearest photons, with the paper's one-sided search (only
// photons with d . n < 0, arriving from the side the normal points to, so light never leaks
// through a wall) and its tangent-plane distance (Lastra et al. 2002: each photon moved along
// its direction onto the tangent plane at x); plain 3D distance as a switch for comparison.
// The kd-tree is a balanced one of our own: the photons themselves in median order.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "luxfield/image/image.h"
#include "luxfield/render/scene.h"
#include "luxfield/util/hash.h"

namespace luxfield {

struct Photon {
  Vec3 p;          // position
  Vec3 d;          // direction of travel (unit)
  Vec3 n;          // surface normal at p, on the side the photon came from
  Color power;     // W
  int light = -1;  // the light it came from (for guided light sampling)
};

// The density estimate's kernel over the disc of the k nearest photons. The paper's (and
// Jensen's) estimate counts every photon in the disc alike (box); a kernel that falls to 0 at the
// disc's edge lets the photons far from the query, which are the ones from across a light or
// shadow edge, count less, at the price of more noise (variance 4/3 of the box's for Epanechnikov,
// 3/2 for the cone). Every kernel integrates to 1 over the disc, so a uniform density is estimated
// without bias (docs/PHOTONS.md).
enum class DensityKernel {
  Box,           // 1 / (pi r^2)
  Epanechnikov,  // 2 (1 - d^2 / r^2) / (pi r^2)
  Cone,          // 3 (1 - d / r) / (pi r^2), Jensen's cone filter with k = 1
};

struct DensityOptions {
  int k = 64;  // photons per estimate
  DensityKernel kernel = DensityKernel::Box;
  double maxRadius = 0.25;   // metres; no photon beyond it counts
  bool oneSided = true;      // only photons with d . n < 0
  bool tangentPlane = true;  // the paper's distance; false: plain 3D distance
  // Photons arriving within asin(this) of grazing (30 deg at 0.5: |cos| <= this) keep their 3D
  // distance: moving them along their direction onto the tangent plane is unstable there (measured
  // in docs/PHOTONS.md). 0 gives the paper's rule for every photon.
  double tangentMinCos = 0.5;
  // Photons whose own surface normal is further than acos(this) from the query's are not
  // counted (Jensen 2001: photons on another surface, e.g. the top face of a block seen from its
  // lit side just below a convex edge). Off (-1) by default: measured in a room with a block lit
  // on its top and front, rejecting them leaves the disc's other half empty while its area still
  // counts, and the error below the edge does not shrink (worst 8 x 8 region 2.27 % -> 2.31 %,
  // worst 8 x 1 strip 6.6 % -> 7.8 %; photonmap_test.cpp, docs/PHOTONS.md; at 128 x 96 the rows
  // just below the edge read 13-16 % dark with it). `render --normal-cos 0.5` turns it on.
  double minNormalCos = -1;
};

// A subset of a map's photons chosen at random, whatever their positions: photon i (its index in
// the map) belongs to it when a hash of i and the salt falls below share * 2^64. The photons in
// it and those outside it are then two independent samples of the same light (thinning a Poisson
// process), with share and 1 - share of its density. Final gathering's points are such a subset,
// their irradiance estimated from the photons outside it (IrradiancePoints).
class PhotonSubset {
 public:
  PhotonSubset() = default;
  PhotonSubset(double share, uint64_t salt);  // share in [0, 0.5]
  bool contains(uint32_t i) const { return below_ != 0 && mixBits(i ^ salt_) < below_; }
  double share() const { return share_; }

 private:
  double share_ = 0;
  uint64_t salt_ = 0, below_ = 0;
};

class PhotonMap {
 public:
  PhotonMap() = default;
  // Builds the balanced kd-tree over the photons (of all the parts, in turn).
  explicit PhotonMap(std::vector<Photon> photons);
  explicit PhotonMap(std::span<const std::vector<Photon>> parts);

  size_t size() const { return nodes_.size(); }
  // Photon i as stored: single-precision position, direction and power, the normal to 0.01 deg.
  Photon photon(size_t i) const;
  Vec3 position(size_t i) const { return {nodes_[i].p[0], nodes_[i].p[1], nodes_[i].p[2]}; }
  Vec3 direction(size_t i) const { return {nodes_[i].d[0], nodes_[i].d[1], nodes_[i].d[2]}; }
  Color power(size_t i) const { return {data_[i].power[0], data_[i].power[1], data_[i].power[2]}; }
  int light(size_t i) const { return data_[i].light; }

  // The k nearest photons to x (surface normal n) by the chosen metric: indices and squared
  // distances, nearest first; radius2 is the squared distance of the k-th, or the largest
  // radius squared when fewer than k were found.
  struct Neighbours {
    std::vector<uint32_t> index;
    std::vector<double> dist2;
    double radius2 = 0;
  };
  void nearest(Vec3 x, Vec3 n, const DensityOptions& o, Neighbours& out) const;
  // Irradiance sum power / (pi r^2) of the photons arriving at x (the flux density).
  Color irradiance(Vec3 x, Vec3 n, const DensityOptions& o) const;
  // The same from several maps' photons, as from one map of their union (the same photons
  // counted), without building it.
  static Color irradiance(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n,
                          const DensityOptions& o);
  // The same from the photons outside the subsets (leftOut[m] of maps[m]): the k nearest of
  // them, each map's weighed by 1 / (1 - its subset's share), which keeps the estimate unbiased.
  // At one of the left-out photons that photon is not counted: counted, it would always lie at the
  // query, and the estimate would read (k - 1) / (k - 2) of the density (3.3 % too much at k = 32).
  static Color irradianceWithout(std::span<const PhotonMap* const> maps,
                                 std::span<const PhotonSubset> leftOut, Vec3 x, Vec3 n,
                                 const DensityOptions& o);
  // The kernel's weight of a photon at (tangent-plane) distance^2 d2 in a disc of radius^2 r2,
  // times pi r^2: 1 for the box, so that an estimate is sum weight * power / (pi r^2).
  static double kernelWeight(DensityKernel kernel, double d2, double r2);

 private:
  void nearestOne(Vec3 x, Vec3 n, const DensityOptions& o, Neighbours& out) const;
  // skip(map, index): a photon that does not count (and does not set the radius).
  template <typename Skip, typename Found>
  static double nearestAmong(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n,
                             const DensityOptions& o, Skip&& skip, Found&& found);
  // The estimate sum scale(map) * power * kernel / (pi r^2) over the photons skip does not name.
  template <typename Skip, typename Scale>
  static Color irradianceAmong(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n,
                               const DensityOptions& o, Skip&& skip, Scale&& scale);
  struct Filter;
  template <typename F>
  void shrinkingSearch(Vec3 x, double r2, F&& visit) const;

  // A photon in 48 bytes, in two arrays in the tree's order. The nodes are what the searches
  // read (32 bytes): position, direction, split axis, and the photon's surface normal
  // octahedrally encoded in 2 x 16 bits (error below 0.01 deg). Spans of at most kLeaf nodes are
  // leaves, scanned in turn (1.2 times faster than descending them).
  static constexpr size_t kLeaf = 16;
  struct Node {
    float p[3];
    float d[3];
    uint32_t axis;
    uint32_t normal;
  };
  struct Data {
    float power[3];
    int32_t light;
  };
  // Orders nodes and data (the same photons, any order) into the tree.
  void build(std::vector<Node> nodes, std::vector<Data> data);
  std::vector<Node> nodes_;
  std::vector<Data> data_;
};

struct PhotonCounts {
  int64_t direct = 200000, global = 200000, caustic = 0;  // photons emitted for each map
};

struct PhotonMaps {
  PhotonMap direct, global, caustic;
  double emitSeconds = 0;  // particle emission and tracing
  int64_t emitted = 0;     // photons emitted in all
  size_t stored() const { return direct.size() + global.size() + caustic.size(); }
};

// Final gathering's precomputed irradiance (Christensen 1999): points at a random subset of the
// stored photons (PhotonSubset), each holding the irradiance of all three maps there, estimated
// from the photons outside the subset. A gather ray reads the nearest point's irradiance. Points
// that are photons chosen in any way that depends on where the photons lie (every n-th in the
// kd-tree's order), with the estimate from the same photons, are not: a point
// whose neighbourhood happens to hold few photons also has few points around it, so it answers
// for more of the surface, and its estimate is low by the same chance. Every lookup then read
// low: the cloister's indirect light 1.6 % dark at 500,000 points, 3.4 % at 2 M
// (docs/PHOTONS.md; `IrradiancePoints.LookupsReadAUniformDensityWithoutBias`).
class IrradiancePoints {
 public:
  IrradiancePoints() = default;
  // About `points` points (0: a quarter of the photons), globalShare of them from the global map
  // and the rest from the direct and caustic maps, at most a quarter of each map's photons.
  IrradiancePoints(const PhotonMaps& maps, size_t points, double globalShare,
                   const DensityOptions& density);
  // The irradiance at the nearest point (3D distance, within density.maxRadius) whose surface
  // faces the side n points to; black where there is none.
  Color lookup(Vec3 x, Vec3 n) const;
  size_t size() const { return points_.size(); }
  const PhotonMap& points() const { return points_; }  // power: the irradiance there (W/m^2)

 private:
  PhotonMap points_;
  DensityOptions lookup_;
};

// How photon tracing draws each emitted photon's first five numbers (the light's pick and the
// light's four, Light::sampleEmission). Random (the paper's): from a random stream. Quasi-random:
// photon i of a map takes point i ^ (i >> 1) of an Owen-scrambled Sobol sequence (util/qmc.h), so
// the photons cover the lights' rays, and every surface the light reaches directly, evenly. Both
// are unbiased, and the bounces are random in both. The quasi-random photons' density estimates
// are far less noisy, but they lie more evenly than a Poisson pattern, so the box kernel's
// (k - 1) / (pi r_k^2), exact for random photons, reads them about 1 / (2k) low (the k-th photon
// on the disc's edge stands for half a photon, not none); a tapered kernel (epanechnikov, cone),
// whose weight vanishes at the edge, reads both without bias (docs/PHOTONS.md).
enum class PhotonNumbers { Random, QuasiRandom };
PhotonNumbers parsePhotonNumbers(const std::string& s);  // "random", "quasi-random"
std::string toString(PhotonNumbers n);

// Deterministic for a seed (one random stream per block of photons), parallel.
PhotonMaps tracePhotons(const Scene& scene, const PhotonCounts& counts, uint64_t seed,
                        int maxDepth = 32, PhotonNumbers numbers = PhotonNumbers::Random);

enum class DirectMode { Map, Sample, Guided };
DirectMode parseDirectMode(const std::string& s);        // "map", "sample", "guided"
DensityKernel parseDensityKernel(const std::string& s);  // "box", "epanechnikov", "cone"
std::string toString(DirectMode m);

struct PhotonRenderOptions {
  PhotonCounts photons;
  DirectMode direct = DirectMode::Sample;
  DensityOptions density;
  int spp = 4;           // camera samples per pixel
  int gatherRays = 64;   // final-gathering rays per camera sample
  int lightSamples = 1;  // direct: light samples per camera sample (sample, guided)
  uint64_t seed = 1;
  int maxDepth = 32;
  bool finalGather = true;  // false: read the maps straight at the first diffuse hit
  // Precomputed irradiance for final gathering (IrradiancePoints): at about this many photons,
  // chosen at random, at most a quarter of each map's (0: a quarter).
  size_t irradiancePoints = 500000;
  // The share of those points taken from the global map (the rest from the direct and caustic
  // maps): 0.5 measured in the cloister (docs/PHOTONS.md).
  double irradianceGlobalShare = 0.5;
  // The largest search radius of the direct and caustic maps' estimates (metres; 0: that of
  // density). A k-nearest disc in the dark beside a beam's edge grows until it reaches k photons
  // in the light, so the dark side reads too bright: the estimates fall off as k / (pi d^2) with
  // the distance d from the edge. Within a fixed disc of radius r that blur is a plain average
  // (as much light moved out of the beam as into the dark), and beyond r from the edge there is
  // none. The final gathering's lookups and points keep density's radius (docs/PHOTONS.md: 1 cm in
  // the cloister benchmark).
  double directRadius = 0;
  // The direct and caustic maps' estimates from the part of the disc that lies on the surface,
  // where the surface ends within it (a lit face's open edge), not from all of pi r^2: where a
  // sector of the disc (an eighth) holds no photon, every sector is probed by a short ray across
  // the tangent plane, and those with no surface there do not count. Where every sector holds a
  // photon, or the surface goes on, the estimate is unchanged. Without it, a disc within a
  // k-nearest radius of such an edge reads up to half too low (docs/PHOTONS.md: the cloister's
  // narrow lit pier face 1.2-1.6 % dark in its regions).
  bool edgeCorrection = true;
  PhotonNumbers photonNumbers = PhotonNumbers::Random;  // the emitted photons' first numbers
};

struct PhotonRenderStats {
  double tableSeconds = 0;  // importance tables of measured lights (built when the scene loads)
  double emitSeconds = 0;   // particle emission and tracing
  double precomputeSeconds = 0;  // irradiance at photon positions
  double renderSeconds = 0;
  int64_t emitted = 0;
  size_t stored = 0;
  int64_t nonFinite =
      0;  // camera samples whose radiance was NaN or infinite (dropped; a bug if not 0)
};

Image renderPhotonMap(const Scene& scene, const PhotonRenderOptions& o,
                      PhotonRenderStats* stats = nullptr);

}  // namespace luxfield
