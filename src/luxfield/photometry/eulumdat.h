// EULUMDAT (.ldt) photometric files, the European far-field format (DIALux, Relux): reading, and
// the far field as an IES LM-63 profile of type C so that everything that takes an IES file
// (info, project, a scene's far-field light) takes an LDT file too. docs/PHOTOMETRY.md.
//
// The format, line by line (Paul Bourke's notes on EULUMDAT; eulumdat-rs): a company line; the
// type Ityp (0-3) and the symmetry Isym (0-4); Mc C planes Dc apart and Ng intensities per plane
// Dg apart (Dc or Dg of 0: not equidistant, the angles are listed); five text lines; the
// luminaire's and its luminous area's dimensions (mm); the downward flux fraction and the light
// output ratio (%); the intensities' conversion factor; the tilt; n lamp sets (number of lamps,
// negative for absolute photometry; type; total flux, lm; colour; colour rendering; watts); ten
// direct ratios; the Mc C angles and the Ng gamma angles; the intensities of the stored planes in
// cd/klm of the lamps' flux, plane by plane.
//
// Frames: gamma 0 is nadir (the luminaire frame's +z, LM-63's type C vertical 0), C 0 along the
// luminaire's length (+x), C 90 along +y, as LM-63's horizontal angles.
//
// The stored planes by symmetry: Isym 0 all Mc; 1 one (about the vertical axis); 2 C0 to C180
// (symmetric about the C0-C180 plane); 3 C270 through C0 to C90 (symmetric about the C90-C270
// plane); 4 C0 to C90 (both planes).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "luxfield/photometry/ies.h"

namespace luxfield {

struct EulumdatLampSet {
  int count = 1;  // negative: absolute photometry (the flux is the luminaire's)
  std::string type;
  double flux = 0;  // lm, all lamps of the set
  std::string colour, colourRendering;
  double watts = 0;
};

struct EulumdatFile {
  std::string company;
  int type = 1;          // Ityp: 0 point source without symmetry, 1 symmetric about the vertical
                         // axis, 2 linear, 3 point source with other symmetry
  int symmetry = 0;      // Isym, 0-4
  int planes = 0;        // Mc
  double planeStep = 0;  // Dc (0: not equidistant)
  int intensities = 0;   // Ng
  double gammaStep = 0;  // Dg (0: not equidistant)
  std::string reportNumber, luminaireName, luminaireNumber, fileName, dateUser;
  double length = 0, width = 0, height = 0;           // the luminaire, mm (width 0: circular)
  double areaLength = 0, areaWidth = 0;               // its luminous area, mm
  std::array<double, 4> areaHeight{};                 // in the C0, C90, C180, C270 planes, mm
  double downwardFraction = 0, lightOutputRatio = 0;  // %
  double conversionFactor = 1;
  double tilt = 0;  // degrees
  std::vector<EulumdatLampSet> lamps;
  std::array<double, 10> directRatios{};
  std::vector<double> c, gamma;  // all Mc C angles, the Ng gamma angles (degrees)
  std::vector<double> values;    // the stored planes' intensities, cd/klm, plane-major

  // The stored planes (first index into c and their count), by the symmetry.
  int firstPlane() const;
  int storedPlanes() const;
  // The lamps' flux the intensities are per klm of: the first lamp set's.
  double lampFlux() const { return lamps.empty() ? 0 : lamps.front().flux; }
};

// Every problem (a count out of range, counts that disagree with Mc, Ng and the symmetry, angles
// out of order, a value that is not a number, missing values, trailing numbers) is an Error
// naming the file and the line.
EulumdatFile parseEulumdat(const std::string& text, const std::string& name = "EULUMDAT text");
EulumdatFile readEulumdat(const std::filesystem::path& path);

// The far field as a type C LM-63 profile in candela (cd/klm times the lamps' flux in klm and the
// conversion factor): its horizontal angles in LM-63's form of the same symmetry (Isym 0: 0 to
// 360, 1: 0, 2: 0 to 180, 3: 90 to 270, 4: 0 to 90), its keywords from the header.
IesProfile eulumdatProfile(const EulumdatFile& file);

// An IES LM-63 or EULUMDAT file, recognised by content (the extension never decides), as a far
// field.
IesProfile readFarField(const std::filesystem::path& path);

}  // namespace luxfield

namespace luxfield {

// A type C far field as EULUMDAT: every C plane the profile's horizontal angles and their mirror
// images give (the full circle), the gamma angles as they are; the symmetry the data has within
// `tolerance` of its peak intensity, detected (about the axis, both planes, C0-C180, C90-C270, or
// none), and only those planes stored; the intensities in cd/klm of the lamps' flux: the profile's
// lamps where it states them, else absolute photometry (one "lamp" of the profile's own flux, a
// light output ratio of 100 %). The downward flux fraction and the light output ratio come from
// the data; the ten direct ratios (CIE 52 utilisation) are not computed and written as 0. Type B
// profiles are refused.
EulumdatFile eulumdatFromProfile(const IesProfile& profile, double tolerance = 1e-3);

// EULUMDAT text (CRLF line ends, as DIALux writes it), and the file, atomically.
std::string formatEulumdat(const EulumdatFile& file);
void writeEulumdat(const std::filesystem::path& path, EulumdatFile file);

}  // namespace luxfield
