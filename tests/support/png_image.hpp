#pragma once

#include <cairo.h>

#include <cstdint>
#include <filesystem>

namespace fivebar::test {

/// A PNG file read back through Cairo, for checking the pixels of a picture.
class PngImage {
 public:
  explicit PngImage(const std::filesystem::path& path)
      : surface_(cairo_image_surface_create_from_png(path.c_str())) {
    cairo_surface_flush(surface_);
  }
  ~PngImage() { cairo_surface_destroy(surface_); }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;

  bool ok() const { return cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(surface_); }
  int height() const { return cairo_image_surface_get_height(surface_); }
  /// 0xAARRGGBB at a pixel.
  std::uint32_t pixel(int x, int y) const {
    const auto* data = cairo_image_surface_get_data(surface_);
    const int stride = cairo_image_surface_get_stride(surface_);
    return *reinterpret_cast<const std::uint32_t*>(data + y * stride + x * 4);
  }

 private:
  cairo_surface_t* surface_;
};

}  // namespace fivebar::test
