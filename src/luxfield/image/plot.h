// Line plots with axes, ticks, labels and a legend, written as SVG or PNG (by extension),
// drawn with Cairo. Used for the basis figures and, later, the report's plots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace luxfield {

struct PlotSeries {
  std::vector<double> x, y;
  std::string label;
  uint32_t rgb = 0x1f77b4;  // 0xRRGGBB
  double lineWidth = 2.0;
  bool dashed = false;
};

struct Plot {
  std::string title, xLabel, yLabel;
  std::vector<PlotSeries> series;
  int width = 800, height = 500;                 // pixels (PNG) or points (SVG)
  std::optional<double> xMin, xMax, yMin, yMax;  // default: the data's range, padded
  bool zeroLine = true;                          // draw y = 0 when it is in range
};

void writePlot(const std::filesystem::path& path, const Plot& plot);

}  // namespace luxfield
