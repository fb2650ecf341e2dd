#include "luxfield/render/scene.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "luxfield/image/io.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/photometry/eulumdat.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"
#include "luxfield/util/limits.h"
#include "luxfield/util/warp.h"

namespace luxfield {

// ---- camera ---------------------------------------------------------------------------------

Ray Camera::generate(double px, double py, Vec2 u) const {
  const double aspect = static_cast<double>(resX) / resY;
  // [-1, 1] across the image, y up. The scene is right-handed (as OBJ, Blender, glTF and
  // Mitsuba 3): the camera frame has x = up x forward, so a camera looking along -z with +y up
  // has +x on its right, and image right is -x of that frame.
  const double sx = 1 - 2 * px / resX, sy = 1 - 2 * py / resY;
  if (type == Type::Orthographic) {
    const double h = width / aspect;
    const Vec3 o = toWorld.point({0.5 * width * sx, 0.5 * h * sy, 0});
    return {o, normalize(toWorld.vector({0, 0, 1})), 0, 1e30};
  }
  const double th = std::tan(0.5 * fovY);
  const Vec3 dir(sx * th * aspect, sy * th, 1);
  if (type == Type::Pinhole || apertureRadius <= 0)
    return {toWorld.point({0, 0, 0}), normalize(toWorld.vector(dir)), 0, 1e30};
  // Thin lens: through a point of the aperture towards the point in focus.
  const Vec2 disk = sampleUniformDisk(u);
  const Vec3 lens(apertureRadius * disk.x, apertureRadius * disk.y, 0), focus = dir * focusDistance;
  return {toWorld.point(lens), normalize(toWorld.vector(focus - lens)), 0, 1e30};
}

// ---- geometry -------------------------------------------------------------------------------

int Scene::addMaterial(const std::string& name, std::unique_ptr<Material> m) {
  materials.push_back(std::move(m));
  materialNames.push_back(name);
  return static_cast<int>(materials.size()) - 1;
}

void Scene::build() {
  if (built_) fail("scene: built twice");
  for (size_t i = 0; i < meshes.size(); ++i) {
    // Per-vertex attributes hold one entry per vertex or none (a mesh assembled from quads and
    // other pieces may have texture coordinates for some vertices only: then none are used).
    TriangleMesh& mesh = meshes[i];
    if (mesh.uvs.size() != mesh.positions.size()) mesh.uvs.clear();
    if (mesh.normals.size() != mesh.positions.size()) mesh.normals.clear();
    for (uint32_t v : mesh.indices)
      if (v >= mesh.positions.size())
        fail("scene: mesh {} has a triangle index {} beyond its {} vertices", i, v,
             mesh.positions.size());
    const uint32_t id = accel_.addTriangles(meshes[i].positions, meshes[i].indices);
    if (id != geometry_.size()) fail("scene: unexpected Embree geometry id");
    geometry_.push_back({false, i});
  }
  for (size_t i = 0; i < spheres.size(); ++i) {
    const uint32_t id = accel_.addSphere(spheres[i].centre, spheres[i].radius);
    if (id != geometry_.size()) fail("scene: unexpected Embree geometry id");
    geometry_.push_back({true, i});
  }
  if (geometry_.empty()) fail("scene: no shapes");
  accel_.commit();
  std::vector<double> w;
  for (const auto& l : lights)
    w.push_back(l->pathTraceable() ? std::max(0.0, l->power().luminance()) : 0.0);
  if (!w.empty()) lightSelection_ = Distribution1D(w, Lookup::Alias);
  built_ = true;
}

bool Scene::intersect(const Ray& ray, SurfaceHit& h, double& t) const {
  AccelHit a;
  if (!accel_.intersect(ray, a)) return false;
  t = a.t;
  h.p = ray.o + ray.d * a.t;
  const GeometryRef& g = geometry_[a.geometry];
  if (g.sphere) {
    const Sphere& s = spheres[g.index];
    h.ng = normalize(h.p - s.centre);
    h.ns = h.ng;
    h.uv = {0.5 + std::atan2(h.ng.y, h.ng.x) / (2 * kPi),
            std::acos(std::clamp(h.ng.z, -1.0, 1.0)) / kPi};
    h.material = s.material >= 0 ? materials[static_cast<size_t>(s.material)].get() : nullptr;
    h.light = -1;
  } else {
    const TriangleMesh& m = meshes[g.index];
    const uint32_t i0 = m.indices[3 * a.primitive], i1 = m.indices[3 * a.primitive + 1],
                   i2 = m.indices[3 * a.primitive + 2];
    const double b1 = a.u, b2 = a.v, b0 = 1 - b1 - b2;
    h.ng = normalize(cross(m.positions[i1] - m.positions[i0], m.positions[i2] - m.positions[i0]));
    h.ns = m.normals.empty()
               ? h.ng
               : normalize(m.normals[i0] * b0 + m.normals[i1] * b1 + m.normals[i2] * b2);
    if (dot(h.ns, h.ng) < 0) h.ns = -h.ns;
    h.uv = m.uvs.empty() ? Vec2(b1, b2) : m.uvs[i0] * b0 + m.uvs[i1] * b1 + m.uvs[i2] * b2;
    h.material = m.material >= 0 ? materials[static_cast<size_t>(m.material)].get() : nullptr;
    h.light = m.light;
  }
  h.front = dot(ray.d, h.ng) < 0;
  return true;
}

Vec3 spawnPoint(Vec3 p, Vec3 ng, Vec3 dir) {
  const double eps = 1e-4 * (1 + std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));
  return p + ng * (dot(dir, ng) > 0 ? eps : -eps);
}

Vec3 shadingNormal(const SurfaceHit& h, Vec3 rayDir) {
  return h.material && h.material->twoSided() && dot(h.ns, rayDir) > 0 ? -h.ns : h.ns;
}

bool Scene::visible(Vec3 from, Vec3 to) const {
  const Vec3 d = to - from;
  return !accel_.occluded({from, d, 1e-5, 1 - 1e-5});
}

void appendQuad(TriangleMesh& m, Vec3 c, Vec3 e1, Vec3 e2) {
  const auto base = static_cast<uint32_t>(m.positions.size());
  m.positions.insert(m.positions.end(), {c, c + e1, c + e1 + e2, c + e2});
  if (!m.uvs.empty() || m.positions.size() == 4)
    m.uvs.insert(m.uvs.end(), {{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

void appendBox(TriangleMesh& m, Vec3 lo, Vec3 hi, bool inward) {
  const Vec3 dx(hi.x - lo.x, 0, 0), dy(0, hi.y - lo.y, 0), dz(0, 0, hi.z - lo.z);
  // Outward-facing quads (counter-clockwise seen from outside); inward swaps the edges.
  auto quad = [&](Vec3 c, Vec3 a, Vec3 b) {
    inward ? appendQuad(m, c, b, a) : appendQuad(m, c, a, b);
  };
  quad(lo, dy, dx);       // z = lo.z, normal -z
  quad(lo + dz, dx, dy);  // z = hi.z, normal +z
  quad(lo, dz, dy);       // x = lo.x, normal -x
  quad(lo + dx, dy, dz);  // x = hi.x, normal +x
  quad(lo, dx, dz);       // y = lo.y, normal -y
  quad(lo + dy, dz, dx);  // y = hi.y, normal +y
}

namespace {

// The largest coordinate, radius or aperture of a scene, in metres (JsonNode's bound on every
// [x, y, z]): single-precision ray tracing has nothing to do with more.
constexpr double kMaxSceneCoordinate = 1e7;

std::string trimNewline(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// ---- JSON with paths (util/json.h) ---------------------------------------------------------

// A colour: one number (grey) or [r, g, b], not negative.
Color color(const JsonNode& o, const std::string& key, std::optional<Color> def = std::nullopt) {
  if (!o.has(key) && def) {
    (void)o.number(key, 0.0);  // marks the key as known
    return *def;
  }
  const JsonNode n = o.at(key);
  const auto& v = n.json();
  if (v.is_number()) {
    const double x = n.number();
    if (x < 0) n.error(fmt::format("must not be negative, got {}", x));
    return Color(x);
  }
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    n.error("must be a number or [r, g, b]");
  const Color c(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b)) n.error("must be finite");
  if (c.r < 0 || c.g < 0 || c.b < 0) n.error("must not be negative");
  return c;
}

Transform parseTransform(const JsonNode& parent, const std::string& key, const std::string& file,
                         bool rigidLight) {
  if (!parent.has(key)) return Transform();
  const JsonNode t(parent.raw(key), file, parent.pathOf(key));
  t.object();
  Transform out;
  if (rigidLight || t.has("position")) {
    // Lights: position, and the luminaire's +z towards "aim" (a point) or along "direction".
    const Vec3 pos = t.vec3("position", Vec3(0, 0, 0));
    Vec3 dir(0, 0, 1);
    if (t.has("aim") && t.has("direction")) t.error("give either aim or direction");
    if (t.has("aim")) dir = t.vec3("aim") - pos;
    if (t.has("direction")) dir = t.vec3("direction");
    if (!(length(dir) > 0)) t.error("the direction is zero");
    const bool givenUp = t.has("up");
    Vec3 up = t.vec3("up", Vec3(0, 1, 0));
    if (length(cross(up, dir)) < 1e-9 * length(up) * length(dir)) {
      // A given up must fix the roll; the default one (+y) gives way to +x for a light along y.
      if (givenUp)
        t.error(
            fmt::format("up ({} {} {}) is parallel to the direction (or zero): it fixes no roll",
                        up.x, up.y, up.z));
      up = std::abs(dir.y) < 0.9 * length(dir) ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
    }
    // lookAt maps local x = up x forward, y up, z forward: the luminaire frame, right-handed.
    out = Transform::lookAt(pos, pos + dir, up);
  } else {
    const Vec3 tr = t.vec3("translate", Vec3(0, 0, 0));
    Transform rot;
    if (t.has("rotate")) {
      const auto& list = t.raw("rotate");
      if (!list.is_array())
        fail("{}: {}: rotate must be a list of {{\"axis\", \"angle\"}}", file, t.pathOf("rotate"));
      for (size_t i = 0; i < list.size(); ++i) {
        const JsonNode r(list[i], file, t.pathOf("rotate") + "[" + std::to_string(i) + "]");
        r.object();
        const Vec3 axis = r.vec3("axis");
        const double angle = r.number("angle") * kPi / 180;
        r.finish();
        if (!(length(axis) > 0)) r.error("axis is zero");
        rot = Transform::rotate(angle, axis) * rot;
      }
    }
    Vec3 sc(1, 1, 1);
    if (t.has("scale")) {
      const auto& v = t.raw("scale");
      if (v.is_number())
        sc = Vec3(v.get<double>(), v.get<double>(), v.get<double>());
      else
        sc = t.vec3("scale");
      if (!(sc.x > 0 && sc.y > 0 && sc.z > 0)) t.error("scale must be positive");
    }
    out = Transform::translate(tr) * rot * Transform::scale(sc);
  }
  t.finish();
  return out;
}

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& f) {
  const std::filesystem::path p(f);
  return p.is_absolute() ? p : base / p;
}

std::shared_ptr<const Image> loadTexture(const std::filesystem::path& path) {
  Image img = readImage(path);
  if (lowerExtension(path) == ".png")
    for (float& v : img.data()) v = static_cast<float>(srgbToLinear(v));
  return std::make_shared<const Image>(std::move(img));
}

std::unique_ptr<Material> parseMaterial(const JsonNode& m, const std::filesystem::path& base) {
  const std::string type = m.text("type");
  std::unique_ptr<Material> out;
  if (type == "diffuse") {
    const Color a = color(m, "albedo", Color(0.8));
    std::shared_ptr<const Image> tex;
    if (m.has("texture")) tex = loadTexture(resolve(base, m.text("texture")));
    out = makeDiffuse(a, tex);
  } else if (type == "mirror") {
    out = makeMirror(color(m, "reflectance", Color(1)));
  } else if (type == "dielectric") {
    out = makeDielectric(m.positive("eta", 1.5), color(m, "tint", Color(1)));
  } else if (type == "glossy") {
    out = makeGlossy(color(m, "reflectance", Color(0.9)), m.positive("roughness", 0.2));
  } else {
    m.error("unknown material type '" + type + "' (diffuse, mirror, dielectric, glossy)");
  }
  m.finish();
  return out;
}

void transformMesh(TriangleMesh& mesh, const Transform& t) {
  for (Vec3& p : mesh.positions) p = t.point(p);
  for (Vec3& n : mesh.normals) n = normalize(t.normal(n));
}

// Before tinyobjloader reads an OBJ file: it is a regular file (not a device or a folder, which
// would be read without end), and every number of its vertex lines (v, vn, vt) is a finite number
// (tinyobjloader reads "nan" or "abc" as 0 without a word).
void checkObjNumbers(const std::filesystem::path& path, const std::string& file,
                     const std::string& where) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    fail("{}: {}: {} is not a regular file", file, where, path.string());
  std::ifstream in(path);
  std::string line;
  for (size_t n = 1; std::getline(in, line); ++n) {
    if (line.size() < 2 || line[0] != 'v' ||
        !(line[1] == ' ' || line[1] == '\t' ||
          ((line[1] == 'n' || line[1] == 't') && line.size() > 2 &&
           (line[2] == ' ' || line[2] == '\t'))))
      continue;
    const char* p = line.c_str() + (line[1] == ' ' || line[1] == '\t' ? 1 : 2);
    while (true) {
      while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
      if (*p == '\0' || *p == '#') break;
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || !std::isfinite(v) ||
          !(*end == '\0' || *end == ' ' || *end == '\t' || *end == '\r' || *end == '#')) {
        const char* stop = p;
        while (*stop && *stop != ' ' && *stop != '\t' && *stop != '\r') ++stop;
        fail("{}: {}: {}: line {}: '{}' is not a finite number", file, where, path.string(), n,
             std::string(p, stop));
      }
      p = end;
    }
  }
}

// One corner of an OBJ face into the mesh, its indices checked within their lists
// (tinyobjloader resolves negative ones but checks nothing).
void addObjCorner(TriangleMesh& m, const tinyobj::attrib_t& attrib, const tinyobj::index_t& id,
                  size_t f, const std::string& shape, const std::filesystem::path& path,
                  const std::string& file, const std::string& where) {
  const auto within = [](int i, size_t count) { return i >= 0 && static_cast<size_t>(i) < count; };
  if (!within(id.vertex_index, attrib.vertices.size() / 3))
    fail("{}: {}: {}: face {} of shape '{}' names vertex {} of {}", file, where, path.string(),
         f + 1, shape, id.vertex_index + 1, attrib.vertices.size() / 3);
  if (id.normal_index >= 0 && !within(id.normal_index, attrib.normals.size() / 3))
    fail("{}: {}: {}: face {} of shape '{}' names normal {} of {}", file, where, path.string(),
         f + 1, shape, id.normal_index + 1, attrib.normals.size() / 3);
  if (id.texcoord_index >= 0 && !within(id.texcoord_index, attrib.texcoords.size() / 2))
    fail("{}: {}: {}: face {} of shape '{}' names texture coordinate {} of {}", file, where,
         path.string(), f + 1, shape, id.texcoord_index + 1, attrib.texcoords.size() / 2);
  m.positions.emplace_back(attrib.vertices[3 * static_cast<size_t>(id.vertex_index)],
                           attrib.vertices[3 * static_cast<size_t>(id.vertex_index) + 1],
                           attrib.vertices[3 * static_cast<size_t>(id.vertex_index) + 2]);
  if (id.normal_index >= 0)
    m.normals.emplace_back(attrib.normals[3 * static_cast<size_t>(id.normal_index)],
                           attrib.normals[3 * static_cast<size_t>(id.normal_index) + 1],
                           attrib.normals[3 * static_cast<size_t>(id.normal_index) + 2]);
  if (id.texcoord_index >= 0)
    m.uvs.emplace_back(attrib.texcoords[2 * static_cast<size_t>(id.texcoord_index)],
                       attrib.texcoords[2 * static_cast<size_t>(id.texcoord_index) + 1]);
  m.indices.push_back(static_cast<uint32_t>(m.positions.size() - 1));
}

// The OBJ's MTL materials as diffuse materials (Kd, map_Kd), their scene indices in order.
std::vector<int> objMaterials(Scene& scene, const std::filesystem::path& path,
                              const std::vector<tinyobj::material_t>& mats) {
  std::vector<int> mtl;
  for (const auto& m : mats) {
    std::shared_ptr<const Image> tex;
    if (!m.diffuse_texname.empty())
      tex = loadTexture(resolve(path.parent_path(), m.diffuse_texname));
    const Color kd(std::clamp(m.diffuse[0], 0.0f, 1.0f), std::clamp(m.diffuse[1], 0.0f, 1.0f),
                   std::clamp(m.diffuse[2], 0.0f, 1.0f));
    mtl.push_back(scene.addMaterial(path.filename().string() + ":" + m.name, makeDiffuse(kd, tex)));
  }
  return mtl;
}

void loadObj(Scene& scene, const std::filesystem::path& path, int materialOverride,
             const Transform& t, const std::string& file, const std::string& where) {
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.mtl_search_path = path.parent_path().string();
  tinyobj::ObjReader reader;
  if (!std::filesystem::exists(path))
    fail("{}: {}: OBJ file {} not found", file, where, path.string());
  checkObjNumbers(path, file, where);
  if (!reader.ParseFromFile(path.string(), cfg))
    fail("{}: {}: {}: {}", file, where, path.string(),
         reader.Error().empty() ? "cannot parse" : trimNewline(reader.Error()));
  const auto& attrib = reader.GetAttrib();
  const auto& mats = reader.GetMaterials();
  // MTL materials become diffuse materials (Kd, map_Kd) unless the shape names one.
  const std::vector<int> mtl =
      materialOverride < 0 ? objMaterials(scene, path, mats) : std::vector<int>{};
  int fallback = materialOverride;
  if (fallback < 0)
    fallback = scene.addMaterial(path.filename().string() + ":default", makeDiffuse(Color(0.8)));
  std::map<int, TriangleMesh> byMaterial;
  for (const auto& shape : reader.GetShapes()) {
    const auto& ix = shape.mesh.indices;
    for (size_t f = 0; f < ix.size() / 3; ++f) {
      const int mid = shape.mesh.material_ids.empty() ? -1 : shape.mesh.material_ids[f];
      const int material =
          materialOverride >= 0
              ? materialOverride
              : (mid >= 0 && static_cast<size_t>(mid) < mtl.size() ? mtl[static_cast<size_t>(mid)]
                                                                   : fallback);
      TriangleMesh& m = byMaterial[material];
      m.material = material;
      for (size_t k = 0; k < 3; ++k)
        addObjCorner(m, attrib, ix[3 * f + k], f, shape.name, path, file, where);
    }
  }
  if (byMaterial.empty()) fail("{}: {}: {} has no triangles", file, where, path.string());
  for (auto& [id, m] : byMaterial) {
    if (m.normals.size() != m.positions.size()) m.normals.clear();
    if (m.uvs.size() != m.positions.size()) m.uvs.clear();
    transformMesh(m, t);
    // A NaN, infinite or absurdly far vertex would vanish from the accelerator (or abort it).
    for (const Vec3& p : m.positions)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
          std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > kMaxSceneCoordinate)
        fail(
            "{}: {}: {}: a vertex at ({}, {}, {}) (after the transform) is not a coordinate "
            "(finite, at most {:g} m)",
            file, where, path.string(), p.x, p.y, p.z, kMaxSceneCoordinate);
    scene.meshes.push_back(std::move(m));
  }
}

// The steps of parseScene, one section of the scene file each.

Camera parseCamera(const JsonNode& c, const std::string& file) {
  Camera cam;
  const std::string type = c.text("type", "pinhole");
  if (type == "pinhole")
    cam.type = Camera::Type::Pinhole;
  else if (type == "thinlens")
    cam.type = Camera::Type::ThinLens;
  else if (type == "orthographic")
    cam.type = Camera::Type::Orthographic;
  else
    c.error("unknown camera type '" + type + "' (pinhole, thinlens, orthographic)");
  const Vec3 eye = c.vec3("eye"), target = c.vec3("target"), up = c.vec3("up", Vec3(0, 1, 0));
  if (!(length(target - eye) > 0) || length(cross(up, target - eye)) < 1e-12)
    c.error("eye, target and up must define a view");
  cam.toWorld = Transform::lookAt(eye, target, up);
  cam.fovY = c.positive("fov", 40) * kPi / 180;
  if (cam.fovY >= kPi) c.error("fov must be below 180 degrees");
  if (c.has("resolution")) {
    const auto& r = c.raw("resolution");
    // Read as what JSON holds (64-bit) before narrowing: [4294967297, 1] wrapped to 1 x 1.
    auto side = [&](const nlohmann::json& x) -> int {
      if (!x.is_number_integer() ||
          (x.is_number_unsigned() && x.get<uint64_t>() > uint64_t{kMaxImageSide}) ||
          x.get<int64_t>() < 1 || x.get<int64_t>() > kMaxImageSide)
        fail("{}: camera.resolution: must be [width, height] in 1..{}, got {}", file, kMaxImageSide,
             r.dump());
      return static_cast<int>(x.get<int64_t>());
    };
    if (!r.is_array() || r.size() != 2)
      fail("{}: camera.resolution: must be [width, height] in 1..{}, got {}", file, kMaxImageSide,
           r.dump());
    cam.resX = side(r[0]);
    cam.resY = side(r[1]);
  }
  cam.width = c.length("width", 1);
  cam.apertureRadius =
      c.has("aperture") ? c.at("aperture").signedLength() : c.number("aperture", 0.0);
  if (cam.apertureRadius < 0) c.error("aperture must not be negative");
  if (cam.apertureRadius > kMaxSceneCoordinate)
    c.error(fmt::format("aperture: {:g} m is more than {:g} m", cam.apertureRadius,
                        kMaxSceneCoordinate));
  cam.focusDistance = c.length("focus", length(target - eye));
  if (cam.focusDistance > kMaxSceneCoordinate || cam.width > kMaxSceneCoordinate)
    c.error(fmt::format("focus ({:g} m) and width ({:g} m) must be at most {:g} m",
                        cam.focusDistance, cam.width, kMaxSceneCoordinate));
  c.finish();
  return cam;
}

// The scene's named materials, by name -> index.
class MaterialNames {
 public:
  MaterialNames(Scene& scene, const JsonNode& top, const std::filesystem::path& base,
                const std::string& file)
      : file_(file) {
    if (!top.has("materials")) return;
    const auto& ms = top.raw("materials");
    if (!ms.is_object()) fail("{}: materials: must be an object of named materials", file);
    for (auto it = ms.begin(); it != ms.end(); ++it) {
      const JsonNode m(it.value(), file, "materials." + it.key());
      m.object();
      ids_[it.key()] = scene.addMaterial(it.key(), parseMaterial(m, base));
    }
  }
  // The material an object names (-1: none, where that is allowed).
  int of(const JsonNode& o, bool optional) const {
    if (!o.has("material")) {
      if (optional) return -1;
      o.error("missing material");
    }
    const std::string name = o.text("material");
    const auto it = ids_.find(name);
    if (it == ids_.end()) fail("{}: {}: unknown material '{}'", file_, o.pathOf("material"), name);
    return it->second;
  }

 private:
  std::string file_;
  std::map<std::string, int> ids_;
};

void parseShape(Scene& scene, const JsonNode& s, const MaterialNames& materials,
                const std::filesystem::path& base, const std::string& file,
                const std::string& where) {
  const std::string type = s.text("type");
  if (type == "obj") {
    const int mat = materials.of(s, true);
    const Transform t = parseTransform(s, "transform", file, false);
    loadObj(scene, resolve(base, s.text("file")), mat, t, file, where);
  } else if (type == "sphere") {
    const int mat = materials.of(s, false);
    const Vec3 centre = s.vec3("centre");
    const double radius = s.length("radius");
    if (radius > kMaxSceneCoordinate)
      s.error(fmt::format("radius: {:g} m is more than {:g} m", radius, kMaxSceneCoordinate));
    scene.spheres.push_back({centre, radius, mat});
  } else {
    TriangleMesh m;
    m.material = materials.of(s, false);
    if (type == "quad") {
      appendQuad(m, s.vec3("corner"), s.vec3("edge1"), s.vec3("edge2"));
      if (!(length(cross(m.positions[1] - m.positions[0], m.positions[3] - m.positions[0])) > 0))
        s.error("degenerate quad");
    } else if (type == "box") {
      const Vec3 lo = s.vec3("min"), hi = s.vec3("max");
      if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
        s.error("max must exceed min on every axis");
      appendBox(m, lo, hi, s.boolean("inward", false));
    } else if (type == "crypt") {
      const int mat = m.material;
      const double bay = s.length("bay", 4), height = s.length("height", 3);
      const double baysX = s.positive("baysX", 4), baysZ = s.positive("baysZ", 3),
                   tessellation = s.positive("tessellation", 24);
      if (baysX != std::floor(baysX) || baysZ != std::floor(baysZ) || baysX * baysZ > 400)
        s.error(fmt::format("baysX, baysZ: {} x {} is not whole numbers of at most 400 bays", baysX,
                            baysZ));
      if (tessellation < 2 || tessellation > 256 || tessellation != std::floor(tessellation))
        s.error(fmt::format("tessellation: {} is not a whole number in 2-256", tessellation));
      m = makeCrypt(bay, static_cast<int>(baysX), static_cast<int>(baysZ), height,
                    static_cast<int>(tessellation));
      m.material = mat;
    } else if (type == "cloister") {
      const int mat = m.material;
      const double side = s.length("side", 20), height = s.length("height", 4);
      const double arches = s.positive("arches", 7), tessellation = s.positive("tessellation", 18);
      if (arches > 100 || arches != std::floor(arches))
        s.error(fmt::format("arches: {} is not a whole number in 1-100", arches));
      if (tessellation < 2 || tessellation > 256 || tessellation != std::floor(tessellation))
        s.error(fmt::format("tessellation: {} is not a whole number in 2-256", tessellation));
      m = makeCloister(side, static_cast<int>(arches), height, static_cast<int>(tessellation));
      m.material = mat;
    } else {
      s.error("unknown shape type '" + type + "' (obj, quad, box, sphere, crypt, cloister)");
    }
    transformMesh(m, parseTransform(s, "transform", file, false));
    scene.meshes.push_back(std::move(m));
  }
  s.finish();
}

// One light; an area light also adds its emitting quad to the scene's meshes.
// A measured light field as a light (or, with the far-field option, its own far field): the file
// in its storage and reconstruction, its emission table opened or built beside it.
std::unique_ptr<Light> parseLightFieldLight(Scene& scene, const JsonNode& l,
                                            const std::filesystem::path& base,
                                            const std::string& file, const SceneOptions& options,
                                            double scale) {
  std::unique_ptr<Light> light;
  const Transform t = parseTransform(l, "transform", file, true);
  const std::filesystem::path f = resolve(base, l.text("file"));
  const StorageKind storage = withContext(file + ": " + l.pathOf("storage"), [&] {
    return parseStorageKind(l.text("storage", "auto"));
  });
  const FieldReconstruction reconstruction =
      withContext(file + ": " + l.pathOf("reconstruction"), [&] {
        const FieldReconstruction r =
            parseFieldReconstruction(l.text("reconstruction", "nonnegative"));
        if (r == FieldReconstruction::Signed)
          fail(
              "'signed' has negative radiance, which no light can emit; use nonnegative or "
              "clamped");
        return r;
      });
  auto lf = std::make_shared<const LightField>(readLightField(f, storage, reconstruction));
  const Lookup lookup = withContext(file + ": " + l.pathOf("lookup"),
                                    [&] { return parseLookup(l.text("lookup", "alias")); });
  const TableLayout layout = withContext(file + ": " + l.pathOf("layout"), [&] {
    return parseTableLayout(l.text("layout", "views"));
  });
  const SamplerOptions o{lookup, CellSampling::Exact, layout};
  const auto t0 = std::chrono::steady_clock::now();
  auto sampler =
      std::make_shared<const EmissionSampler>(EmissionSampler::open(*lf, defaultTablePath(f), o));
  scene.tableSeconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (options.farField) {
    light = makeFarFieldLight(*sampler, t, scale, options.farFieldRays);
    ++scene.farFieldLights;
  } else {
    light = makeLightFieldLight(lf, sampler, t, scale);
  }
  return light;
}

std::unique_ptr<Light> parseLight(Scene& scene, const JsonNode& l,
                                  const std::filesystem::path& base, const std::string& file,
                                  const SceneOptions& options) {
  const std::string type = l.text("type");
  const double scale = l.has("scale") ? l.positive("scale") : 1.0;
  std::unique_ptr<Light> light;
  if (type == "point") {
    if (l.has("power") == l.has("intensity")) l.error("give either intensity (W/sr) or power (W)");
    const Color I = l.has("power") ? color(l, "power") / (4 * kPi) : color(l, "intensity");
    light = makePointLight(l.vec3("position"), I * scale);
  } else if (type == "spot") {
    const double outer = l.positive("angle", 30) * kPi / 180,
                 inner =
                     l.number("inner", l.has("angle") ? 0.8 * outer * 180 / kPi : 24) * kPi / 180;
    light = makeSpotLight(l.vec3("position"), l.vec3("direction"), color(l, "intensity") * scale,
                          outer, inner);
  } else if (type == "area") {
    const Vec3 c = l.vec3("corner"), e1 = l.vec3("edge1"), e2 = l.vec3("edge2");
    light = withContext(file + ": " + l.pathOf("edge1"),
                        [&] { return makeAreaLight(c, e1, e2, color(l, "radiance") * scale); });
    TriangleMesh m;
    appendQuad(m, c, e1, e2);
    m.light = static_cast<int>(scene.lights.size());
    scene.meshes.push_back(std::move(m));
  } else if (type == "ies") {
    const Transform t = parseTransform(l, "transform", file, true);
    light = makeIesLight(
        std::make_shared<const IesProfile>(readFarField(resolve(base, l.text("file")))), t, scale);
  } else if (type == "lightfield") {
    light = parseLightFieldLight(scene, l, base, file, options, scale);
  } else if (type == "luminaire") {
    const Transform t = parseTransform(l, "transform", file, true);
    nlohmann::json params = l.has("params") ? l.raw("params") : nlohmann::json::object();
    // File parameters (the projector's slide) are relative to the scene file's folder, as every
    // file a scene names.
    if (params.is_object() && params.contains("slide") && params["slide"].is_string() &&
        !params["slide"].get<std::string>().empty())
      params["slide"] = resolve(base, params["slide"].get<std::string>()).string();
    light = makeLuminaireLight(
        std::shared_ptr<const Luminaire>(makeLuminaire(l.text("name"), params)), t, scale);
  } else if (type == "tm25") {
    const Transform t = parseTransform(l, "transform", file, true);
    auto rays = std::make_shared<const RaySet>(readTm25(resolve(base, l.text("file"))));
    if (options.farField) {
      light = makeFarFieldLight(*rays, t, scale);
      ++scene.farFieldLights;
    } else {
      light = makeTm25Light(std::move(rays), t, scale);
    }
  } else {
    l.error("unknown light type '" + type +
            "' (point, spot, area, ies, lightfield, luminaire, tm25)");
  }
  l.finish();
  // Finite inputs whose product is not (a scale of 1e308 times a power): refused with the values.
  const Color p = light->power();
  if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b))
    l.error(fmt::format(
        "the light's power is not finite ({} {} {} W: scale {:g} times the light's own)", p.r, p.g,
        p.b, scale));
  return light;
}

}  // namespace

std::unique_ptr<Scene> parseScene(const nlohmann::json& j, const std::filesystem::path& base,
                                  const std::string& file, const SceneOptions& options) {
  auto scene = std::make_unique<Scene>();
  const JsonNode top(j, file);
  top.object();
  {
    const JsonNode c = top.at("camera");
    c.object();
    scene->camera = parseCamera(c, file);
  }
  const MaterialNames materials(*scene, top, base, file);
  const auto& shapes = top.raw("shapes");
  if (!shapes.is_array() || shapes.empty()) fail("{}: shapes: must be a non-empty list", file);
  for (size_t i = 0; i < shapes.size(); ++i) {
    const std::string where = "shapes[" + std::to_string(i) + "]";
    const JsonNode s(shapes[i], file, where);
    s.object();
    parseShape(*scene, s, materials, base, file, where);
  }
  if (top.has("lights")) {
    const auto& ls = top.raw("lights");
    if (!ls.is_array()) fail("{}: lights: must be a list", file);
    for (size_t i = 0; i < ls.size(); ++i) {
      const JsonNode l(ls[i], file, "lights[" + std::to_string(i) + "]");
      l.object();
      auto light = parseLight(*scene, l, base, file, options);
      scene->lights.push_back(std::move(light));
    }
  }
  top.finish();
  scene->build();
  return scene;
}

std::unique_ptr<Scene> loadScene(const std::filesystem::path& path, const SceneOptions& options) {
  if (!std::filesystem::exists(path)) fail("{}: scene file not found", path.string());
  const nlohmann::json j = parseJsonText(readTextFile(path), path.string());
  return parseScene(j, path.parent_path(), path.string(), options);
}

}  // namespace luxfield
