#pragma once
// The one software rasteriser (pictures that a person looks at: render.png of the blocks, the
// frames of a recorded collapse): flat-shaded triangles, z-buffered, PNG-encoded; and the one
// image decoder (heightmap targets).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace masonry::raster {

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  ///< row-major, row 0 at the top
  std::vector<double> depth;       ///< per pixel; smaller is nearer
  Image(int w, int h, unsigned char background);
};

/// Fills the screen-space triangle (x, y in pixels, y down; z = depth) with `colour` (RGB in
/// [0, 1], clamped) where it is nearer than what is there. Pixel centres at +0.5; a pixel is
/// inside when its barycentric coordinates are all ≥ 0; degenerate triangles draw nothing.
void fill_triangle(Image& img, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& colour);

/// Draws the segment a-b (pixels, y down, z = depth), `width` pixels wide, where it is no
/// farther than what is there plus `depth_bias` (edges of a face drawn over that face).
void draw_line(Image& img, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& colour,
               double depth_bias, double width = 1.0);

/// PNG bytes of the image (stb_image_write).
std::string encode_png(const Image& img);

/// A grey image decoded from a file's bytes: row-major, row 0 at the top, values in [0, 1]
/// (16 bits where the file has them).
struct GreyImage {
  int width = 0, height = 0;
  std::vector<double> pixels;
};
/// Decodes PNG, JPEG, BMP, TGA, GIF, PSD, HDR (stb_image) and binary PGM/PPM (P5/P6, 8 or 16 bits,
/// any maxval; read here because stb 2.27's PNM reader is wrong at 16 bits) to grey in [0, 1]
/// (RGB by luma weights 0.30, 0.59, 0.11; alpha ignored). The size is read from the header and
/// checked (at most `max_pixels`, at least 2 x 2) before anything is decoded: a small compressed
/// file can hold a huge image. \throws InvalidInput with the reason ("has W x H pixels (at most
/// N)", "must be at least 2 x 2 pixels", "cannot be decoded: <stb reason>").
GreyImage decode_grey_image(const std::string& bytes, double max_pixels);

}  // namespace masonry::raster
