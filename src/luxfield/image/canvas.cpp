#include "luxfield/image/canvas.h"

#include <cairo.h>

#include "luxfield/util/error.h"
#include "luxfield/util/limits.h"
#include "luxfield/util/math.h"

namespace luxfield {

struct Canvas::Impl {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  int width = 0, height = 0;
};

Canvas::Canvas(int width, int height, double background) : impl_(std::make_unique<Impl>()) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide)
    fail("canvas size {}x{} is invalid", width, height);
  impl_->width = width;
  impl_->height = height;
  impl_->surface = cairo_image_surface_create(CAIRO_FORMAT_A8, width, height);
  impl_->cr = cairo_create(impl_->surface);
  cairo_set_operator(impl_->cr, CAIRO_OPERATOR_SOURCE);
  cairo_set_source_rgba(impl_->cr, 0, 0, 0, background);
  cairo_paint(impl_->cr);
}

Canvas::~Canvas() {
  cairo_destroy(impl_->cr);
  cairo_surface_destroy(impl_->surface);
}

void Canvas::fillRect(double x, double y, double w, double h, double grey) {
  cairo_set_source_rgba(impl_->cr, 0, 0, 0, grey);
  cairo_rectangle(impl_->cr, x, y, w, h);
  cairo_fill(impl_->cr);
}

void Canvas::fillCircle(double cx, double cy, double r, double grey) {
  cairo_set_source_rgba(impl_->cr, 0, 0, 0, grey);
  cairo_arc(impl_->cr, cx, cy, r, 0, 2 * kPi);
  cairo_fill(impl_->cr);
}

void Canvas::strokeCircle(double cx, double cy, double r, double lineWidth, double grey) {
  cairo_set_source_rgba(impl_->cr, 0, 0, 0, grey);
  cairo_set_line_width(impl_->cr, lineWidth);
  cairo_arc(impl_->cr, cx, cy, r, 0, 2 * kPi);
  cairo_stroke(impl_->cr);
}

void Canvas::text(double x, double y, double size, const std::string& s, double grey, bool bold) {
  cairo_set_source_rgba(impl_->cr, 0, 0, 0, grey);
  cairo_select_font_face(impl_->cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(impl_->cr, size);
  cairo_move_to(impl_->cr, x, y);
  cairo_show_text(impl_->cr, s.c_str());
}

Image Canvas::toImage() const {
  cairo_surface_flush(impl_->surface);
  const unsigned char* data = cairo_image_surface_get_data(impl_->surface);
  const int stride = cairo_image_surface_get_stride(impl_->surface);
  Image img(impl_->width, impl_->height, 1);
  for (int y = 0; y < impl_->height; ++y)
    for (int x = 0; x < impl_->width; ++x) img.at(x, y) = data[y * stride + x] / 255.0f;
  return img;
}

}  // namespace luxfield
