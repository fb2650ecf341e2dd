// The light field file (docs/FORMAT.md): one OpenEXR image holding all views as a mosaic
// (view (m, n) is the tile in column m, row Nv - 1 - n, so any EXR viewer shows the grid of views
// as seen from behind the luminaire), float32 R, G, B, with the geometry and metadata as JSON in
// the string attribute "luxfield".
#pragma once

#include <filesystem>

#include "luxfield/lightfield/lightfield.h"

namespace luxfield {

inline constexpr const char* kLightFieldFormat = "luxfield-lightfield";
inline constexpr int kLightFieldVersion = 1;

void writeLightField(const std::filesystem::path& path, const LightField& lf);
// What writeLightField checks before it writes (an .exr name in a writable folder): commands call
// it before their work so a bad --out fails in a second, not after the measurement.
void checkLightFieldOutput(const std::filesystem::path& path);
// Validates the header against the file before allocating; every problem is an Error naming
// the file and the key or value.
LightField readLightField(const std::filesystem::path& path,
                          StorageKind storage = StorageKind::Float32);
// The same, as a consumer reads it (nonnegative.h: fieldFor): the non-negative field is derived
// at load from the measured coefficients (the file keeps the measurement).
LightField readLightField(const std::filesystem::path& path, StorageKind storage,
                          FieldReconstruction reconstruction);

// The JSON header on its own (for `luxfield info` and tests).
nlohmann::json lightFieldHeader(const LightField& lf);

}  // namespace luxfield
