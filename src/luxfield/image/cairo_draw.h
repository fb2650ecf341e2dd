// What the Cairo drawings (plots, polar diagrams) share: colours, anchored text, and writing a
// drawing as SVG or PNG by the path's extension (atomically). Internal to image/.
#pragma once

#include <cairo.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace luxfield {

void setRgb(cairo_t* cr, uint32_t rgb, double alpha = 1.0);
// `s` with its box's point (ax, ay) in [0, 1]^2 (0, 0: top left) at (x, y), turned by `angle`.
void drawText(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay,
              double angle = 0);
// `what` names the drawing in errors ("plot", "polar diagram").
void writeDrawing(const std::filesystem::path& path, int width, int height, const char* what,
                  const std::function<void(cairo_t*)>& draw);

}  // namespace luxfield
