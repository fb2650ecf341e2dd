// Tone mapping, the one way every picture of the project is made from linear data (docs/FORMAT.md,
// docs/SCENE.md): linear RGB times a scale, clamped to [0, 1], sRGB-encoded, 8-bit PNG. The
// automatic scale maps the 99.5th percentile of the luminance to 1; pictures meant to be compared
// share one scale.
#pragma once

#include <filesystem>

#include "luxfield/image/image.h"

namespace luxfield {

// 1 / the 99.5th percentile of the luminance (1 for a black or empty image).
double toneMapScale(const Image& linear);
// The image times `scale`, as three channels (a grey image repeated), negatives clamped to 0.
Image scaled(const Image& linear, double scale);
// writePng of scaled(linear, scale), 8 bit, sRGB-encoded.
void writeToneMapped(const std::filesystem::path& png, const Image& linear, double scale);

}  // namespace luxfield
