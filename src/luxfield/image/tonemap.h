// Tone mapping, the one way every picture of the project is made from linear data (docs/FORMAT.md,
// docs/SCENE.md): linear RGB times a scale, clamped to [0, 1], sRGB-encoded, 8-bit PNG. The
// automatic scale maps the 99.5th percentile of the luminance to 1; pictures meant to be compared
// share one scale.
//
// Renders have a tone curve of their own (renderPreview below): exposure from the lit part of the
// frame and a filmic shoulder that keeps a beam's highlights instead of clipping them.
#pragma once

#include <string>

#include <filesystem>

#include "luxfield/image/image.h"

namespace luxfield {

// 1 / the 99.5th percentile of the luminance (1 for a black or empty image).
double toneMapScale(const Image& linear);
// The image times `scale`, as three channels (a grey image repeated), negatives clamped to 0.
Image scaled(const Image& linear, double scale);
// writePng of scaled(linear, scale), 8 bit, sRGB-encoded.
void writeToneMapped(const std::filesystem::path& png, const Image& linear, double scale);

// How a render becomes a picture (docs/SCENE.md, `render --tone`; the EXR stays linear):
//   Filmic (default): exposure puts the log-average luminance of the lit pixels (those above 1 %
//     of the 99.9th percentile: a dark room's black does not count) at mid grey 0.18, then the
//     ACES filmic curve fitted by Narkowicz (2015), x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)
//     per channel: a toe, mid grey at 0.27, a shoulder that reaches white only at 40 x mid
//     grey, so a beam 10 x brighter than the room it lights keeps its shape.
//   Clip (the projections' rule): the 99.5th percentile of the luminance maps to 1, the rest is
//     clipped.
enum class ToneCurve { Filmic, Clip };
ToneCurve parseToneCurve(const std::string& s);  // "filmic", "clip"
std::string toString(ToneCurve t);
// The scale Filmic applies to the linear image (1 for a black image).
double litExposureScale(const Image& linear);
// The ACES fit, for x >= 0 (0 for x <= 0).
double filmicCurve(double x);
// The picture of a render: `stops` = NaN for automatic exposure (Filmic: litExposureScale; Clip:
// toneMapScale), else the linear image times 2^stops; three channels in [0, 1], linear (writePng
// encodes sRGB).
Image renderPreview(const Image& linear, ToneCurve curve, double stops);
void writeRenderPreview(const std::filesystem::path& png, const Image& linear, ToneCurve curve,
                        double stops);

// The signed difference of two pictures of one scene as false colour: t = (Y(a) - Y(b)) / level,
// black at 0, towards red-yellow where a is brighter and towards blue-cyan where it is darker,
// full at |t| = range (linear, for writePng's sRGB encoding).
Image signedDifferenceMap(const Image& a, const Image& b, double level, double range);

}  // namespace luxfield
