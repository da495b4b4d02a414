#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/image.h"

namespace vg {

void write_exr(const Image& image, const std::string& path) {
  const int w = image.width(), h = image.height();
  std::vector<float> rgb(image.values().begin(), image.values().end());
  write_atomically(path, [&](const std::string& tmp) {
    Imf::Header header(w, h);
    const char* names[3] = {"R", "G", "B"};
    for (const char* n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    Imf::OutputFile file(tmp.c_str(), header);
    Imf::FrameBuffer fb;
    for (int c = 0; c < 3; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(rgb.data() + c), sizeof(float) * 3,
                                     sizeof(float) * 3 * w));
    file.setFrameBuffer(fb);
    file.writePixels(h);
  });
}

Image read_exr(const std::string& path) {
  try {
    Imf::InputFile file(path.c_str());
    Imath::Box2i dw = file.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    std::vector<float> rgb(size_t(w) * h * 3, 0.f);
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
      if (!file.header().channels().findChannel(names[c]))
        throw std::runtime_error(std::string("no channel ") + names[c]);
      char* base = reinterpret_cast<char*>(rgb.data() + c) -
                   (size_t(dw.min.x) + size_t(dw.min.y) * w) * sizeof(float) * 3;
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base, sizeof(float) * 3, sizeof(float) * 3 * w));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    Image img(w, h);
    std::copy(rgb.begin(), rgb.end(), img.values().begin());
    return img;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read EXR (" + e.what() + ")");
  }
}

namespace {

void write_png_rgb8(const std::vector<unsigned char>& rgb, int w, int h, const std::string& path) {
  write_atomically(path, [&](const std::string& tmp) {
    FILE* fp = std::fopen(tmp.c_str(), "wb");
    if (!fp) throw std::runtime_error("cannot write " + path);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      std::fclose(fp);
      throw std::runtime_error("cannot write PNG " + path);
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h; ++y)
      png_write_row(png, const_cast<unsigned char*>(rgb.data() + size_t(y) * w * 3));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fclose(fp) != 0) throw std::runtime_error("cannot write " + path);
  });
}

unsigned char to_byte(double v) { return (unsigned char)std::lround(std::clamp(v, 0.0, 1.0) * 255.0); }

// Diverging map: t in [-1, 1] -> blue (-1), white (0), red (+1).
void diverging(double t, unsigned char* out) {
  t = std::clamp(t, -1.0, 1.0);
  const double blue[3] = {0.23, 0.30, 0.75}, red[3] = {0.71, 0.02, 0.15};
  const double* end = t < 0 ? blue : red;
  double a = std::abs(t);
  for (int c = 0; c < 3; ++c) out[c] = to_byte((1 - a) * 1.0 + a * end[c]);
}

}  // namespace

void write_png_radiance(const Image& image, const std::string& path) {
  std::vector<unsigned char> rgb(image.values().size());
  for (size_t i = 0; i < rgb.size(); ++i)
    rgb[i] = to_byte(std::pow(std::max(image.values()[i], 0.0), 1 / 2.2));
  write_png_rgb8(rgb, image.width(), image.height(), path);
}

double gradient_display_scale(const Image& image) {
  std::vector<double> mags;
  mags.reserve(image.pixel_count());
  const auto& v = image.values();
  for (size_t i = 0; i + 2 < v.size(); i += 3) {
    double m = std::abs((v[i] + v[i + 1] + v[i + 2]) / 3.0);
    if (std::isfinite(m)) mags.push_back(m);
  }
  if (mags.empty()) return 1.0;
  size_t k = std::min(mags.size() - 1, size_t(0.995 * double(mags.size())));
  std::nth_element(mags.begin(), mags.begin() + k, mags.end());
  double s = mags[k];
  return s > 0 ? s : 1.0;
}

double write_png_gradient(const Image& image, const std::string& path, double scale) {
  return write_png_gradient_row({&image}, path, scale);
}

double write_png_gradient_row(const std::vector<const Image*>& images, const std::string& path,
                              double scale) {
  if (images.empty()) throw std::runtime_error("no image for " + path);
  if (!(scale > 0)) scale = gradient_display_scale(*images.front());
  const int w = images.front()->width(), h = images.front()->height(), gap = 2;
  const int total_w = int(images.size()) * w + (int(images.size()) - 1) * gap;
  std::vector<unsigned char> rgb(size_t(total_w) * h * 3, 255);
  for (size_t k = 0; k < images.size(); ++k) {
    const auto& v = images[k]->values();
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        size_t i = (size_t(y) * w + x) * 3;
        double g = (v[i] + v[i + 1] + v[i + 2]) / 3.0;
        diverging(std::isfinite(g) ? g / scale : 0.0, &rgb[(size_t(y) * total_w + k * (w + gap) + x) * 3]);
      }
  }
  write_png_rgb8(rgb, total_w, h, path);
  return scale;
}

}  // namespace vg
