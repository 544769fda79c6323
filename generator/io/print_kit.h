#pragma once
// Stage 8, 3D printing: each block laid on the bed and the kit packed onto printer plates.
//
// Pose of a part: the block at print scale (millimetres) turned so that the supporting plane
// with the largest contact lies on the bed (z = 0), then turned about z so that its smallest
// bounding rectangle is axis-aligned, centred on x = y = 0. Candidate planes are the planes of
// the block's triangles that support it (every vertex on one side) and the supporting planes
// parallel to the mean intrados and extrados (a curved face rests on its most protruding
// points). Contact = area of the triangles lying within `contact_tolerance_mm` of the bed (half
// a 0.2 mm first layer: what the slicer's first layer grips). The chosen plane has the largest
// contact among those gripping at least min_contact_fraction of the footprint: a flat face
// (a planar joint, or a nearly flat extrados) rather than a curved face rocking on its crown.
//
// Plates: parts sorted by depth, packed in shelves (rows) onto beds of bed_mm with a margin and
// gaps; as many plates as needed. A part larger than the bed is put on a plate of its own and
// flagged (fits_bed false).
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "generator/core/shell_blocks.h"
#include "generator/io/export.h"

namespace masonry::gen {

struct PrintKitOptions {
  Eigen::Vector2d bed_mm{250.0, 210.0};  ///< printer bed W x D [mm] (--bed WxD)
  double margin_mm = 10.0;               ///< free border of the bed (a slicer's skirt runs ~6 mm out)
  double gap_mm = 4.0;                   ///< between parts
  double contact_tolerance_mm = 0.1;     ///< a triangle within this of the bed touches it
  /// Orientations whose contact is at least this fraction of the part's footprint are
  /// preferred (largest contact among them); when none is, the largest fraction is taken.
  double min_contact_fraction = 0.3;
};

struct PrintPart {
  int id = -1;
  /// STL coordinates [mm] p = rotation * (1000 print_scale (x - centroid)) + offset, x the
  /// block's vertex [m, Z up, assembled]; z_min = 0, the bounding box centred on x = y = 0.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::string face;              ///< "joint" | "intrados" | "extrados": what lies on the bed
  double contact_mm2 = 0.0;      ///< area within contact_tolerance_mm of the bed
  double footprint_mm2 = 0.0;    ///< area of the convex hull of the part's projection on the bed
  Eigen::Vector3d size_mm = Eigen::Vector3d::Zero();  ///< bounding box in the print pose
  int plate = 0;                 ///< 1-based
  Eigen::Vector2d plate_position_mm = Eigen::Vector2d::Zero();  ///< centre of the part on its plate
  bool fits_bed = true;
  std::vector<Eigen::Vector2d> outline_mm;  ///< convex hull of the projection (print pose, CCW)
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  ///< the block's centroid, assembled
  double mm_per_m = 1000.0;      ///< 1000 x print scale
  /// 4x4 row-major: STL coordinates [mm] -> assembled pose [m, full scale, Z up].
  Eigen::Matrix4d to_assembled() const;
};

struct PrintKit {
  std::vector<PrintPart> parts;  ///< one per block, in block order
  int plates = 0;
  PrintKitOptions options;
  double print_scale = 1.0;
};

/// \throws InvalidInput when the bed is not finite and positive or leaves no room after margins.
PrintKit plan_print_kit(const ShellBlocks& t, double print_scale, const PrintKitOptions& o = {});

/// Block `b` in its print pose as binary STL (mm), 80-byte header naming it.
std::string print_stl(const ShellBlocks& t, const PrintKit& kit, int b);
/// 3MF of plate `plate` (1-based): one object per part in its print pose, one build item per
/// part at its place on the bed (bed origin at the front-left corner, millimetres).
/// \throws IoError when the zip cannot be written.
std::string plate_3mf(const ShellBlocks& t, const PrintKit& kit, int plate);
/// Printed map of a plate: the bed, each part's outline and id (to label the printed parts).
std::string plate_svg(const PrintKit& kit, int plate);
/// Parts manifest (JSON/CSV): id, name, course, mass, volume, neighbours, supported, convex,
/// file (stl/B0000.stl), plate and plate file, print size, face on the bed, contact and
/// footprint, position on the plate and the transform back to the assembled pose.
std::string print_manifest_json(const ShellBlocks& t, const PrintKit& kit, const ExportOptions& o);
std::string print_manifest_csv(const ShellBlocks& t, const PrintKit& kit, const ExportOptions& o);

/// Parses "WxD" in millimetres (e.g. "250x210"). \throws InvalidInput naming `what`.
Eigen::Vector2d parse_bed(const std::string& text, const std::string& what);

}  // namespace masonry::gen
