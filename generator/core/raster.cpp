#include "generator/core/raster.h"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>

#include "generator/core/errors.h"

namespace masonry::raster {

Image::Image(int w, int h, unsigned char background)
    : width(w), height(h), rgb(size_t(w) * size_t(h) * 3, background), depth(size_t(w) * size_t(h), 1e300) {}

void fill_triangle(Image& img, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& colour) {
  const double sx[3] = {a.x(), b.x(), c.x()}, sy[3] = {a.y(), b.y(), c.y()}, sz[3] = {a.z(), b.z(), c.z()};
  const int x0 = std::max(0, int(std::floor(std::min({sx[0], sx[1], sx[2]})))),
            x1 = std::min(img.width - 1, int(std::ceil(std::max({sx[0], sx[1], sx[2]}))));
  const int y0 = std::max(0, int(std::floor(std::min({sy[0], sy[1], sy[2]})))),
            y1 = std::min(img.height - 1, int(std::ceil(std::max({sy[0], sy[1], sy[2]}))));
  const double den = (sy[1] - sy[2]) * (sx[0] - sx[2]) + (sx[2] - sx[1]) * (sy[0] - sy[2]);
  if (!(std::abs(den) >= 1e-12)) return;
  unsigned char rgb[3];
  for (int ch = 0; ch < 3; ++ch) rgb[ch] = static_cast<unsigned char>(255 * std::clamp(colour[ch], 0.0, 1.0));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      const double l0 = ((sy[1] - sy[2]) * (px - sx[2]) + (sx[2] - sx[1]) * (py - sy[2])) / den;
      const double l1 = ((sy[2] - sy[0]) * (px - sx[2]) + (sx[0] - sx[2]) * (py - sy[2])) / den;
      const double l2 = 1 - l0 - l1;
      if (l0 < 0 || l1 < 0 || l2 < 0) continue;
      const double z = l0 * sz[0] + l1 * sz[1] + l2 * sz[2];
      const size_t i = size_t(y) * size_t(img.width) + size_t(x);
      if (z >= img.depth[i]) continue;
      img.depth[i] = z;
      for (int ch = 0; ch < 3; ++ch) img.rgb[3 * i + size_t(ch)] = rgb[ch];
    }
}

void draw_line(Image& img, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& colour,
               double depth_bias, double width) {
  const double len = std::hypot(b.x() - a.x(), b.y() - a.y());
  if (!std::isfinite(len)) return;
  const int n = std::max(1, int(std::ceil(2 * len)));
  const int r = std::max(0, int(std::floor(0.5 * (width - 1))));
  unsigned char rgb[3];
  for (int ch = 0; ch < 3; ++ch) rgb[ch] = static_cast<unsigned char>(255 * std::clamp(colour[ch], 0.0, 1.0));
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector3d p = a + (b - a) * (double(k) / n);
    const int cx = int(std::floor(p.x())), cy = int(std::floor(p.y()));
    for (int y = cy - r; y <= cy + r; ++y)
      for (int x = cx - r; x <= cx + r; ++x) {
        if (x < 0 || y < 0 || x >= img.width || y >= img.height) continue;
        const size_t i = size_t(y) * size_t(img.width) + size_t(x);
        if (p.z() > img.depth[i] + depth_bias) continue;
        img.depth[i] = std::min(img.depth[i], p.z());
        for (int ch = 0; ch < 3; ++ch) img.rgb[3 * i + size_t(ch)] = rgb[ch];
      }
  }
}

std::string encode_png(const Image& img) {
  std::string png;
  stbi_write_png_to_func(
      [](void* ctx, void* data, int size) { static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size)); },
      &png, img.width, img.height, 3, img.rgb.data(), img.width * 3);
  return png;
}

namespace {

void check_size(double w, double h, double max_pixels) {
  if (w * h > max_pixels)
    throw InvalidInput("has " + std::to_string(static_cast<long long>(w)) + " x " + std::to_string(static_cast<long long>(h)) +
                       " pixels (at most " + std::to_string(static_cast<long long>(max_pixels)) + ")");
  if (w < 2 || h < 2)
    throw InvalidInput("must be at least 2 x 2 pixels (it has " + std::to_string(static_cast<long long>(w)) + " x " +
                       std::to_string(static_cast<long long>(h)) + ")");
}

/// Binary PGM/PPM (P5, P6), read here rather than by stb_image 2.27 (Debian 12), which reads
/// 16-bit samples in host byte order (PNM's are big-endian), ignores maxval, and converts a 16-bit
/// PPM to grey with its 8-bit routine, returning half the buffer it claims (a heap overflow found
/// by fuzz_heightmap). Samples are scaled by maxval; grey from RGB by stb's luma weights.
GreyImage decode_pnm(const std::string& bytes, double max_pixels) {
  size_t pos = 2;
  auto integer = [&](const char* what) {
    for (;;) {  // whitespace and comments before each header field
      while (pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
      if (pos < bytes.size() && bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n' && bytes[pos] != '\r') ++pos;
        continue;
      }
      break;
    }
    double v = 0;
    const size_t start = pos;
    while (pos < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[pos])) && v < 1e9) v = 10 * v + (bytes[pos++] - '0');
    if (pos == start || v >= 1e9) throw InvalidInput(std::string("cannot be decoded: PNM header has no valid ") + what);
    return v;
  };
  const int channels = bytes[1] == '5' ? 1 : 3;
  const double w = integer("width"), h = integer("height");
  check_size(w, h, max_pixels);
  const double maxval = integer("maxval");
  if (maxval < 1 || maxval > 65535) throw InvalidInput("cannot be decoded: PNM maxval must be in [1, 65535]");
  if (pos >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[pos])))
    throw InvalidInput("cannot be decoded: PNM header does not end in a whitespace");
  ++pos;
  const size_t bps = maxval > 255 ? 2 : 1, n = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (bytes.size() - pos < n * size_t(channels) * bps)
    throw InvalidInput("cannot be decoded: PNM raster is shorter than " + std::to_string(static_cast<long long>(w)) + " x " +
                       std::to_string(static_cast<long long>(h)) + " pixels");
  const auto* raster = reinterpret_cast<const unsigned char*>(bytes.data() + pos);
  auto sample = [&](size_t k) {
    const double v = bps == 1 ? raster[k] : 256.0 * raster[2 * k] + raster[2 * k + 1];
    return std::min(v, maxval) / maxval;
  };
  GreyImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.pixels.resize(n);
  for (size_t i = 0; i < n; ++i)
    img.pixels[i] = channels == 1 ? sample(i) : (77.0 * sample(3 * i) + 150.0 * sample(3 * i + 1) + 29.0 * sample(3 * i + 2)) / 256.0;
  return img;
}

}  // namespace

GreyImage decode_grey_image(const std::string& bytes, double max_pixels) {
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max())) throw InvalidInput("is larger than 2 GiB");
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '6')) return decode_pnm(bytes, max_pixels);
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const int n = static_cast<int>(bytes.size());
  int w = 0, h = 0, ch = 0;
  if (!stbi_info_from_memory(data, n, &w, &h, &ch))
    throw InvalidInput(std::string("cannot be decoded: ") + stbi_failure_reason());
  check_size(w, h, max_pixels);
  // Loaded in its own channels (req_comp 0) and made grey here, by stb's luma weights (77, 150, 29)
  // / 256; alpha is ignored. (stb's own channel conversion is what overflowed on 16-bit PPM.)
  unsigned short* px = stbi_load_16_from_memory(data, n, &w, &h, &ch, 0);
  if (!px) throw InvalidInput(std::string("cannot be decoded: ") + stbi_failure_reason());
  if (ch < 1 || ch > 4) {
    stbi_image_free(px);
    throw InvalidInput("has " + std::to_string(ch) + " channels (1 to 4 expected)");
  }
  GreyImage img;
  img.width = w;
  img.height = h;
  img.pixels.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  const size_t c = static_cast<size_t>(ch);
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    const unsigned short* p = px + c * i;
    const double grey = c < 3 ? p[0] : (77.0 * p[0] + 150.0 * p[1] + 29.0 * p[2]) / 256.0;
    img.pixels[i] = grey / 65535.0;
  }
  stbi_image_free(px);
  return img;
}

}  // namespace masonry::raster
