// The upper bounds of every size a user can ask for, in one place. A size is
// checked against its bound where it is parsed, with the same bound whether it comes from the
// command line, a scene or capture file or the library's API, so no request ends in an
// allocation failure or a run that never ends.
#pragma once

#include <cstddef>
#include <cstdint>

namespace luxfield {

// The largest image side made or read from a size (pixels): renders, projections, simulated
// sensors and screens, printed slides, plots.
inline constexpr int kMaxImageSide = 16384;
// Photons or rays that are streamed (counted, binned, written) rather than kept: 2^36, hours of
// work at the sampler's speed.
inline constexpr uint64_t kMaxStreamedPhotons = uint64_t{1} << 36;
// Photons kept in memory (a photon map, a ray file written from memory): 2^31, tens of GB.
inline constexpr uint64_t kMaxStoredPhotons = uint64_t{1} << 31;
// The deepest nesting of arrays and objects in a JSON file luxfield reads (scenes, capture.json,
// reference.json, a light field's header): every format nests under 10 levels; the provenance a
// light field carries copies its capture.json's one level down. Deeper text is refused before it
// is parsed, so nothing (the parser, a dump, a walk over the document) recurses without a bound.
inline constexpr int kMaxJsonDepth = 128;

}  // namespace luxfield
