#pragma once
// An RGB image of doubles (radiance or its derivative) and its file formats.
#include <cstddef>
#include <string>
#include <vector>

#include "core/vec3.h"

namespace vg {

class Image {
 public:
  Image() = default;
  Image(int width, int height) : width_(width), height_(height), data_(size_t(width) * height * 3, 0.0) {}

  int width() const { return width_; }
  int height() const { return height_; }
  size_t pixel_count() const { return size_t(width_) * height_; }
  bool empty() const { return data_.empty(); }

  Color get(int x, int y) const {
    size_t i = index(x, y);
    return {data_[i], data_[i + 1], data_[i + 2]};
  }
  void set(int x, int y, const Color& c) {
    size_t i = index(x, y);
    data_[i] = c.x, data_[i + 1] = c.y, data_[i + 2] = c.z;
  }
  /// Adds other (the same size) pixel by pixel: a boundary term onto an interior one.
  Image& operator+=(const Image& other) {
    for (size_t i = 0; i < data_.size(); ++i) data_[i] += other.data_[i];
    return *this;
  }
  /// Channel values in row-major RGB order.
  const std::vector<double>& values() const { return data_; }
  std::vector<double>& values() { return data_; }

 private:
  size_t index(int x, int y) const { return (size_t(y) * width_ + x) * 3; }
  int width_ = 0, height_ = 0;
  std::vector<double> data_;
};

/// Writes float RGB OpenEXR, atomically (temporary name, then rename).
void write_exr(const Image& image, const std::string& path);
/// Reads the R, G, B channels of an OpenEXR file; throws std::runtime_error naming the file.
Image read_exr(const std::string& path);

/// 8-bit sRGB PNG of a radiance image (clamped, gamma 2.2).
void write_png_radiance(const Image& image, const std::string& path);
/// 8-bit PNG of a derivative image in a diverging map (blue < 0, white = 0, red > 0), symmetric about zero.
/// The scale is `scale` if positive, else the 99.5th percentile of |mean of channels|. Returns the scale
/// used.
double write_png_gradient(const Image& image, const std::string& path, double scale = 0.0);
/// Several gradient images side by side (same scale, 2-pixel gaps), left to right in the given order.
double write_png_gradient_row(const std::vector<const Image*>& images, const std::string& path, double scale);
/// The scale write_png_gradient would pick.
double gradient_display_scale(const Image& image);

}  // namespace vg
