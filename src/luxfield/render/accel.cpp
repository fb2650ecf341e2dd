#include "luxfield/render/accel.h"

#include <embree3/rtcore.h>

#include <limits>
#include <string>

#include "luxfield/util/error.h"

namespace luxfield {

struct Accel::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string error;
  bool committed = false;

  void check(const char* what) {
    if (!error.empty()) {
      const std::string e = error;
      error.clear();
      fail("Embree ({}): {}", what, e);
    }
  }
};

namespace {
void onError(void* user, RTCError code, const char* message) {
  auto* impl = static_cast<Accel::Impl*>(user);
  if (impl->error.empty())
    impl->error = std::string(message ? message : "") + " (code " + std::to_string(code) + ")";
}
}  // namespace

Accel::Accel() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device)
    fail("Embree: cannot create a device (error {})", static_cast<int>(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(impl_->device, onError, impl_.get());
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  impl_->check("new scene");
}

Accel::~Accel() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

uint32_t Accel::addTriangles(const std::vector<Vec3>& vertices,
                             const std::vector<uint32_t>& indices) {
  if (impl_->committed) fail("Accel: geometry added after commit");
  if (indices.size() % 3 != 0 || indices.empty()) fail("Accel: a mesh needs whole triangles");
  for (uint32_t i : indices)
    if (i >= vertices.size())
      fail("Accel: vertex index {} out of range ({} vertices)", i, vertices.size());
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
  auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), indices.size() / 3));
  impl_->check("mesh buffers");
  for (size_t i = 0; i < vertices.size(); ++i) {
    v[3 * i] = static_cast<float>(vertices[i].x);
    v[3 * i + 1] = static_cast<float>(vertices[i].y);
    v[3 * i + 2] = static_cast<float>(vertices[i].z);
  }
  std::copy(indices.begin(), indices.end(), idx);
  rtcCommitGeometry(g);
  const uint32_t id = rtcAttachGeometry(impl_->scene, g);
  rtcReleaseGeometry(g);
  impl_->check("mesh");
  primitives_ += indices.size() / 3;
  return id;
}

uint32_t Accel::addSphere(Vec3 c, double r) {
  if (impl_->committed) fail("Accel: geometry added after commit");
  if (!(r > 0)) fail("Accel: sphere radius must be positive");
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
  auto* p = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
  impl_->check("sphere buffer");
  p[0] = static_cast<float>(c.x);
  p[1] = static_cast<float>(c.y);
  p[2] = static_cast<float>(c.z);
  p[3] = static_cast<float>(r);
  rtcCommitGeometry(g);
  const uint32_t id = rtcAttachGeometry(impl_->scene, g);
  rtcReleaseGeometry(g);
  impl_->check("sphere");
  primitives_ += 1;
  return id;
}

void Accel::commit() {
  rtcCommitScene(impl_->scene);
  impl_->check("commit");
  impl_->committed = true;
}

bool Accel::intersect(const Ray& ray, AccelHit& hit) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(ray.o.x);
  rh.ray.org_y = static_cast<float>(ray.o.y);
  rh.ray.org_z = static_cast<float>(ray.o.z);
  rh.ray.dir_x = static_cast<float>(ray.d.x);
  rh.ray.dir_y = static_cast<float>(ray.d.y);
  rh.ray.dir_z = static_cast<float>(ray.d.z);
  rh.ray.tnear = static_cast<float>(ray.tmin);
  rh.ray.tfar = static_cast<float>(std::min(ray.tmax, 1e30));
  rh.ray.mask = 0xffffffffu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.geometry = rh.hit.geomID;
  hit.primitive = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  hit.ng = Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  return true;
}

bool Accel::occluded(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r{};
  r.org_x = static_cast<float>(ray.o.x);
  r.org_y = static_cast<float>(ray.o.y);
  r.org_z = static_cast<float>(ray.o.z);
  r.dir_x = static_cast<float>(ray.d.x);
  r.dir_y = static_cast<float>(ray.d.y);
  r.dir_z = static_cast<float>(ray.d.z);
  r.tnear = static_cast<float>(ray.tmin);
  r.tfar = static_cast<float>(std::min(ray.tmax, 1e30));
  r.mask = 0xffffffffu;
  rtcOccluded1(impl_->scene, &ctx, &r);
  return r.tfar < 0;  // Embree sets tfar to -inf on a hit
}

}  // namespace luxfield
