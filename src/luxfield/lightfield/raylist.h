// A fixed ray set in a luminaire's frame (a measured ray file's rays as plain arrays): what
// acquisition measures into the basis (acquire/rays.h) and what a TM-25 file holds
// (photometry/tm25.h, RaySet::rayList).
#pragma once

#include <array>
#include <vector>
#include "luxfield/image/color.h"

#include "luxfield/util/math.h"

namespace luxfield {

struct RayList {
  std::vector<Vec3> origins, directions;  // metres; unit directions
  std::vector<Color> flux;                // per ray and channel, in the set's unit (W, or lm)
  size_t size() const { return origins.size(); }
};

}  // namespace luxfield
