// Polar diagrams, written as SVG or PNG (by extension), drawn with Cairo like the line plots: the
// classic photometric polar intensity diagram's canvas. The angle is measured from straight down
// (the nadir, 0) and grows to the right (+) and to the left (-), up to 180 at the top; the radius
// is the value. Rings with their values, spokes every 30 degrees with their angles, a legend,
// and radial marks (a beam's edges).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace luxfield {

struct PolarSeries {
  std::vector<double> angleDeg, value;  // angle from the nadir, -180..180; value >= 0
  std::string label;
  uint32_t rgb = 0xd62728;  // 0xRRGGBB
  double lineWidth = 2.0;
  bool dashed = false;
};

// A radial line from the centre to the outer ring at angleDeg, with a label by its end.
struct PolarMark {
  double angleDeg = 0;
  std::string label;
  uint32_t rgb = 0x555555;
};

struct PolarPlot {
  std::string title, unit;  // the unit labels the rings ("cd/klm")
  std::string note, note2;  // two lines under the diagram
  std::vector<PolarSeries> series;
  std::vector<PolarMark> marks;
  double rMax = 0;                // the outer ring; 0: a round value above the data
  int width = 620, height = 700;  // pixels (PNG) or points (SVG)
};

// The outer ring for a maximum value: 1, 1.5, 2, 2.5, 3, 4, 5, 6, 8 times a power of ten, the
// smallest not below it; and its ring step (a quarter, a fifth, a third or a half of it).
double polarOuterRing(double maxValue);
double polarRingStep(double outer);

void writePolarPlot(const std::filesystem::path& path, const PolarPlot& plot);

}  // namespace luxfield
