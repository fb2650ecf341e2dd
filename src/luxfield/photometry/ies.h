// IES LM-63 photometric files (far-field intensity distributions): reading versions 1986,
// 1991, 1995, 2002 and 2019, photometric types C and B, every horizontal symmetry, TILT=NONE
// and TILT=INCLUDE; writing LM-63-2019 type C.
//
// Frames. The luminaire frame has its emission axis along +z, which LM-63 calls nadir.
//   Type C: vertical angle gamma from +z (0..180), horizontal angle C about z from +x towards
//     +y (C = 0 along +x, C = 90 along +y). Symmetries by the last horizontal angle: 0 (about
//     the axis), 90 (quadrants), 180 (about the C0-C180 plane), 360 (none); a first angle of 90
//     and last of 270: about the C90-C270 plane.
//   Type B: the polar axis is the luminaire's y axis; H = atan2(x, z) rotates about it (-90..90),
//     V = asin(y) is the elevation towards +y (-90..90). Horizontal angles from 0 mean symmetry
//     about H = 0, vertical ones from 0 symmetry about V = 0.
// Intensity is interpolated bilinearly in the two angles (the usual reading of LM-63 grids);
// the zonal flux integrates exactly that interpolant over the sphere.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "luxfield/image/image.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/util/math.h"

namespace luxfield {

struct IesTilt {
  std::string mode = "NONE";  // NONE or INCLUDE (a TILT=<file> reference is rejected)
  int lampGeometry = 1;
  std::vector<double> angles, factors;
};

struct IesProfile {
  std::string version = "IES:LM-63-2019";  // the first line as read; "" for LM-63-1986
  std::vector<std::pair<std::string, std::string>> keywords;  // [KEY] value, [MORE] merged
  IesTilt tilt;
  int lamps = 1;
  double lumensPerLamp = -1;  // -1: absolute photometry
  // The lamps' flux (lamps x lumens per lamp); 0 for absolute photometry.
  double lampFlux() const { return lumensPerLamp > 0 ? lamps * lumensPerLamp : 0; }
  double multiplier = 1;
  int photometricType = 1;                   // 1 = C, 2 = B, 3 = A (not supported)
  int unitsType = 2;                         // 1 feet, 2 metres
  double width = 0, length = 0, height = 0;  // luminous opening, in unitsType
  double ballastFactor = 1;
  double futureUse =
      1;  // ballast-lamp photometric factor (1995, 2002) or file generation type (2019)
  double inputWatts = 0;
  std::vector<double> vertical, horizontal;  // degrees
  std::vector<double> candela;               // horizontal-major: candela[h * vertical.size() + v]

  // cd towards a luminaire-frame direction (normalised here), with the multiplier, ballast
  // factor (and, before 2019, the ballast-lamp factor) and the tilt factor at 0 degrees applied.
  double intensity(Vec3 direction) const;
  // The same at type C angles (degrees): C about z from +x, gamma from +z. At the poles a
  // direction has no azimuth, but a grid may hold one value per plane there: they are read a
  // hair away from the pole, on their own plane.
  double intensityAt(double c, double gamma) const;
  // Lumens: the exact integral of the bilinear interpolant over the sphere.
  double totalFlux() const;
  double scale() const;
  std::string keyword(const std::string& key) const;  // "" when absent
  // The photometric centre in the luminaire frame: the keyword [_LUXFIELD_CENTRE] "x y z" in
  // metres (luxfield writes the centre of S there), else the origin.
  Vec3 centre() const;
  // Irradiance (lux for cd) on the plane z = distance of the luminaire frame at (x, y): I cos / r^2
  // of a point source at the photometric centre (0 behind it).
  double irradiance(double distance, double x, double y) const;
};

// The far field's illuminance on a plane of the luminaire frame (ProjectionSpec's distance, size,
// centre, resolution; row 0 at the top), averaged over 3 x 3 Gauss points per pixel; grey RGB.
Image projectIes(const IesProfile& profile, const ProjectionSpec& plane);

// Every problem (unknown version line, missing TILT, bad counts, non-monotonic angles, angle
// ranges that fit no symmetry, too few values, trailing numbers) is an Error naming the file.
IesProfile readIes(const std::filesystem::path& path);
IesProfile parseIes(const std::string& text, const std::string& name = "IES text");
// LM-63-2019 (the profile's version is ignored), atomically.
void writeIes(const std::filesystem::path& path, const IesProfile& profile);
std::string formatIes(const IesProfile& profile);

}  // namespace luxfield
