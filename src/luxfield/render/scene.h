// A scene (docs/SCENE.md): camera, shapes with materials, lights; loaded from JSON.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/render/accel.h"
#include "luxfield/render/lights.h"
#include "luxfield/render/material.h"
#include "luxfield/sampling/distribution.h"

namespace luxfield {

struct Camera {
  enum class Type { Pinhole, ThinLens, Orthographic };
  Type type = Type::Pinhole;
  Transform toWorld;                             // local: x right, y up, z forward
  double fovY = 0.7;                             // radians (pinhole, thin lens)
  double width = 1;                              // metres across (orthographic)
  double apertureRadius = 0, focusDistance = 1;  // thin lens
  int resX = 256, resY = 256;
  // A primary ray through film position (px, py) in pixels (0..resX, 0..resY, y down), lens sample
  // u.
  Ray generate(double px, double py, Vec2 u) const;
};

struct TriangleMesh {
  std::vector<Vec3> positions, normals;  // normals: per vertex, optional
  std::vector<Vec2> uvs;                 // optional
  std::vector<uint32_t> indices;
  int material = -1;
  int light = -1;  // area light index when the mesh is an emitter
};

struct SurfaceHit {
  Vec3 p, ng,
      ns;  // geometric and shading normal (unit, facing the incoming ray's side: see `front`)
  Vec2 uv;
  const Material* material = nullptr;  // nullptr: an absorbing emitter
  int light = -1;
  bool front = true;  // the ray hit the side the geometric normal points to
};

class Scene {
 public:
  Camera camera;
  std::vector<std::unique_ptr<Material>> materials;
  std::vector<std::string> materialNames;
  std::vector<std::unique_ptr<Light>> lights;
  std::vector<TriangleMesh> meshes;
  struct Sphere {
    Vec3 centre;
    double radius;
    int material;
  };
  std::vector<Sphere> spheres;

  // Adds the geometry to the accelerator and the light selection distribution (by power).
  void build();
  bool intersect(const Ray& ray, SurfaceHit& hit, double& t) const;
  bool visible(Vec3 from, Vec3 to) const;  // shadow ray between two points (impostors do not block)
  // Impostors are transparent emitters for every ray (camera, bounce, shadow, photon and gather
  // rays alike): a ray crossing one from its front before tmax picks up its radiance, where the
  // estimator counts emission, and goes on to what lies behind it. Calls f(light index, Le) for
  // each impostor crossed (at most one per light: each is one flat, one-sided rectangle).
  template <class F>
  void forEachImpostor(const Ray& ray, double tmax, F&& f) const {
    Ray probe = ray;
    probe.tmax = tmax;
    for (size_t i = 0; i < lights.size(); ++i) {
      double t = 0;
      Color le;
      if (lights[i]->hitImpostor(probe, t, le)) f(static_cast<int>(i), le);
    }
  }
  const Distribution1D& lightSelection() const { return lightSelection_; }
  double lightSelectionPdf(int light) const {
    return lightSelection_.pmf(static_cast<uint32_t>(light));
  }
  size_t primitiveCount() const { return accel_.primitiveCount(); }
  const Accel& accel() const { return accel_; }
  int addMaterial(const std::string& name, std::unique_ptr<Material> m);
  double tableSeconds = 0;  // building or loading the emission tables of measured lights
  int farFieldLights = 0;   // measured lights replaced by their far fields (SceneOptions::farField)

 private:
  Accel accel_;
  struct GeometryRef {
    bool sphere;
    size_t index;
  };
  std::vector<GeometryRef> geometry_;
  Distribution1D lightSelection_;
  bool built_ = false;
};

// A point just off a surface on the side `dir` leaves towards, so the ray does not hit the
// surface it starts on; and that ray.
Vec3 spawnPoint(Vec3 p, Vec3 ng, Vec3 dir);
inline Ray spawnRay(Vec3 p, Vec3 ng, Vec3 dir) { return {spawnPoint(p, ng, dir), dir, 0, 1e30}; }
// The normal the hit's material is evaluated with for a ray along rayDir (Material::twoSided).
Vec3 shadingNormal(const SurfaceHit& h, Vec3 rayDir);

// Every problem (missing file, bad JSON, unknown key, wrong type, unknown material or light) is
// an Error naming the scene file and the JSON path. Relative file names are resolved against
// the scene file's folder.
// farField (`render --far-field`): every measured light (lightfield, tm25) replaced by its own far
// field at its photometric centre (makeFarFieldLight), the rest of the scene as it is.
struct SceneOptions {
  bool farField = false;
  uint64_t farFieldRays = 4000000;  // photons binned into a light field's far field
};
std::unique_ptr<Scene> loadScene(const std::filesystem::path& path,
                                 const SceneOptions& options = {});
std::unique_ptr<Scene> parseScene(const nlohmann::json& j, const std::filesystem::path& base,
                                  const std::string& name, const SceneOptions& options = {});

// Procedural built-in geometry.
void appendQuad(TriangleMesh& m, Vec3 corner, Vec3 e1, Vec3 e2);
void appendBox(TriangleMesh& m, Vec3 lo, Vec3 hi, bool inward);
TriangleMesh makeCrypt(double bay, int baysX, int baysZ, double height, int tessellation);
TriangleMesh makeCloister(double side, int arches, double height, int tessellation);

}  // namespace luxfield
