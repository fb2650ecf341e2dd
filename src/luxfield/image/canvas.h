// A small grey-level drawing surface (Cairo underneath) for procedural pictures such as the
// built-in projector slide: rectangles, circles, text. Values are linear in [0, 1].
#pragma once

#include <memory>
#include <string>

#include "luxfield/image/image.h"

namespace luxfield {

class Canvas {
 public:
  Canvas(int width, int height, double background = 0);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  void fillRect(double x, double y, double w, double h, double grey);
  void fillCircle(double cx, double cy, double r, double grey);
  void strokeCircle(double cx, double cy, double r, double lineWidth, double grey);
  // Text with its baseline starting at (x, y), `size` pixels high, DejaVu Sans.
  void text(double x, double y, double size, const std::string& s, double grey, bool bold = false);
  // One channel, linear grey (no antialiasing gamma: coverage is linear).
  Image toImage() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace luxfield
