// Scene files: the JSON, and the OBJ/MTL it may name. The input is the scene JSON, optionally
// followed by a line "#OBJ" and an OBJ file (mesh.obj beside the scene) and a line "#MTL" and its
// material library (mesh.mtl).
#include "fuzz_util.h"
#include "luxfield/render/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  std::string_view all(reinterpret_cast<const char*>(data), size), json = all, obj, mtl;
  if (const size_t o = all.find("\n#OBJ\n"); o != std::string_view::npos) {
    json = all.substr(0, o);
    obj = all.substr(o + 6);
    if (const size_t m = obj.find("\n#MTL\n"); m != std::string_view::npos) {
      mtl = obj.substr(m + 6);
      obj = obj.substr(0, m);
    }
  }
  fuzz::writeInput("mesh.obj", obj);
  fuzz::writeInput("mesh.mtl", mtl);
  const auto path = fuzz::writeInput("scene.json", json);
  fuzz::expectCleanFailure([&] { (void)loadScene(path); });
  return 0;
}
