// IES TM-25-13 ray files: the lighting industry's binary near-field source format.
//
// Layout (little-endian; section numbers of TM-25-13 section 4.7):
//   4.7.1 file header, 256 bytes: "TM25", int32 version 2013, int32 creation method
//         (0 simulation, 1 measurement), float luminous flux (lm), float radiant flux (W),
//         uint64 ray count, char[28] ISO 8601 date, int32 start position, int32 spectral data
//         identifier (0 none, 1 single wavelength, 2 per-ray wavelength, 3 spectral table,
//         4 table per ray), float wavelength, float minimum and maximum wavelength (nm), int32
//         number of spectral tables, int32 number of additional ray items, int32 size of the
//         additional text block (bytes, a multiple of 32), 168 reserved bytes;
//   4.7.2 data flags: 8 int32 (position = 1, direction = 1, radiant flux, wavelength, luminous
//         flux, Stokes, tristimulus, spectrum index);
//   4.7.3 description: 9 blocks of 1000 UTF-32 characters (name, manufacturer, model creator,
//         ray file creator, equipment, camera, light source operation, additional information,
//         data reference);
//   4.7.4 spectral tables (int32 pair count, float pairs (wavelength, weight)), padded to 32
//         bytes; 4.7.5 additional column names, 512 bytes of UTF-32 each; 4.7.6 the text block;
//   then the rays, 4-byte floats each in this order, present per the flags: x y z (mm),
//   kx ky kz (direction), radiant flux (W), wavelength (nm), luminous flux = tristimulus Y (lm),
//   Stokes S1 S2 S3, tristimulus X, Z, spectrum index, additional items.
//
// luxfield writes: creation method 0 for simulated light fields and 1 for measured ones,
// radiant flux per ray (the mean of R, G, B), no spectral data, start position 0 (not
// specified: the rays start on the sampling plane S, which the text block states), luminous
// flux 0 when unknown (the reference reader, TM25RaySetTools, accepts 0 and rejects NaN).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/lightfield/raylist.h"
#include "luxfield/util/math.h"

namespace luxfield {

struct Tm25Header {
  int32_t creationMethod = 0;
  float luminousFlux = 0, radiantFlux = 0;
  uint64_t rayCount = 0;
  std::string dateTime;  // ISO 8601, at most 28 characters
  int32_t startPosition = 0;
  int32_t spectralId = 0;
  float wavelength = 0, wavelengthMin = 0, wavelengthMax = 0;
  int32_t spectralTables = 0, additionalItems = 0;
  // Data flags 4.7.2.3 - 4.7.2.8.
  bool radiantFluxFlag = true, wavelengthFlag = false, luminousFluxFlag = false, stokesFlag = false,
       tristimulusFlag = false, spectrumIndexFlag = false;
  // 4.7.3.1 - 4.7.3.9.
  std::array<std::string, 9> description;
  std::vector<std::string> additionalColumns;
  std::string additionalText;

  int itemsPerRay() const;
  int radiantFluxItem() const { return radiantFluxFlag ? 6 : -1; }
  int luminousFluxItem() const;
};

struct RaySet {
  Tm25Header header;
  std::vector<float> data;  // rayCount x itemsPerRay

  size_t size() const { return header.rayCount; }
  Vec3 position(size_t i) const;   // metres
  Vec3 direction(size_t i) const;  // unit
  // Radiant flux when present, else luminous flux.
  double flux(size_t i) const;
  double totalFlux() const;
  // The rays as plain arrays (metres, unit directions, flux() in every channel).
  RayList rayList() const;
};

// Atomic. Fails when the header and data disagree.
// Every ray checked as readTm25 checks it (finite positions within 1,000 km, a direction, a finite
// flux >= 0), before anything is written.
void checkRays(const std::filesystem::path& path, const RaySet& rays);
void writeTm25(const std::filesystem::path& path, const RaySet& rays);
// Every structural problem (wrong magic, version, flags, sizes, truncation, trailing bytes,
// non-finite or zero directions, negative flux) is an Error naming the file and the field.
RaySet readTm25(const std::filesystem::path& path);

// The unit of the rays' flux: "W" (radiant) or "lm" (luminous), as the header flags it.
std::string rayFluxUnit(const RaySet& set);
// The header as JSON, for a light field's provenance and `info --json`: the file's name, the
// creation method, date, ray count, the header's and the rays' flux, the description fields.
nlohmann::json rayFileProvenance(const std::string& file, const RaySet& set);

}  // namespace luxfield
