#pragma once
// The one software rasteriser (pictures that a person looks at: render.png of the blocks, the
// frames of a recorded collapse): flat-shaded triangles, z-buffered, PNG-encoded.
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

}  // namespace masonry::raster
