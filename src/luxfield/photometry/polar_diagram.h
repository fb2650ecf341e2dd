// The classic polar intensity diagram of a type C far field, as photometric tools draw it
// (docs/PHOTOMETRY.md, "Polar diagrams"): the C0-C180 plane (solid; C0 to the right of the
// nadir) and the C90-C270 plane (dashed; C90 to the right) in cd/klm, labelled rings, the beam
// angle's edges in the C0-C180 plane marked, the summary's figures in a note.
#pragma once

#include <filesystem>
#include <string>

#include "luxfield/image/polar.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/summary.h"

namespace luxfield {

// cd/klm: per 1000 lm of the lamps' flux where it is known (lampFlux > 0), else of the far
// field's own flux (absolute photometry), as EULUMDAT's intensities are.
PolarPlot polarDiagram(const IesProfile& profile, const std::string& title, double lampFlux = 0);
// By the path's extension: .svg or .png.
void writePolarDiagram(const std::filesystem::path& path, const IesProfile& profile,
                       const std::string& title, double lampFlux = 0);

}  // namespace luxfield
