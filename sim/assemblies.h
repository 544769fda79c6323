#pragma once
// Validation assemblies that sim/ builds itself (scene key `assembly`): voussoir arch, barrel
// vault, block on an incline, harmonic stack. Geometry in metres; z up; y is the depth axis.
#include <string>

#include "generator/core/block.h"

namespace masonry::sim {

struct ArchParams {
  int blocks = 20;          // voussoirs
  double radius = 1.0;      // centre-line radius R [m]
  double thickness = 0.15;  // ring thickness t [m] (radial joints; springings on the ground)
  double depth = 0.5;       // along y [m]
  int extrados_samples = 4; // points per voussoir on the extrados arc (intrados is a chord)
};

struct BarrelParams {
  int blocks = 12;          // voussoirs per ring
  int rings = 4;            // rings along y, alternate rings staggered by half a voussoir
  double radius = 1.0;
  double thickness = 0.25;
  double ring_depth = 0.3;  // [m] per ring
};

struct InclineParams {
  double angle_deg = 20.0;  // slope of the plane
  double width = 0.2;       // b, along the slope [m]
  double height = 0.2;      // h [m]
  double depth = 0.2;       // [m]
  double azimuth_deg = 0.0; // the whole incline turned about z (0: the slope rises toward +x)
};

struct StackParams {
  int blocks = 4;           // n
  double length = 1.0;      // L [m]
  double height = 0.2;      // [m]
  double depth = 0.4;       // [m]
  double overhang_fraction = 0.97;  // of the harmonic limit (L/2) H_n
};

/// The assemblies. Formwork (arch, barrel): one kinematic wedge under each voussoir's intrados,
/// struck radially inward by the formwork protocol (`formwork_directions`).
struct Assembly : gen::BlockAssembly {
  std::vector<Eigen::Vector3d> formwork_directions;  // unit removal direction per formwork body
};

Assembly make_arch(const ArchParams& p, double friction = gen::kDefaultFriction, double density = 2000.0);
Assembly make_barrel(const BarrelParams& p, double friction = gen::kDefaultFriction, double density = 2000.0);
Assembly make_incline(const InclineParams& p, double friction, double density = 2000.0);
Assembly make_stack(const StackParams& p, double friction = gen::kDefaultFriction, double density = 2000.0);

/// Harmonic number H_n; the stack's limit overhang is (L/2) H_n.
double harmonic(int n);

}  // namespace masonry::sim
