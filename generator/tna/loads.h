#pragma once
// Vertex loads (paper §3): p_i = ρ A_i, ρ = density · g · thickness.
#include <Eigen/Core>

#include "generator/tna/form_diagram.h"

namespace masonry::gen {

enum class LoadModel {
  Surface,    // tributary area on the current 3D surface (paper; RhinoVAULT's corner rule)
  Projected,  // plan area (Vouga et al. 2012, compas_tna linear mode): exact linear oracle
};

/// Tributary areas A_i (#V): each loaded face f gives vertex i the area of the two triangles
/// (v_i, mid(v_i v_next), c_f) and (v_i, c_f, mid(v_prev v_i)), c_f the face's vertex
/// centroid, on the surface (x, y, z) or in plan (z ignored). For triangles with acute angles
/// this equals the barycentric (one-third) area; it is the rule of RhinoVAULT/compas_tna.
Eigen::VectorXd tributary_areas(const FormDiagram& form, const Eigen::VectorXd& z,
                                LoadModel model);

/// Vertex loads [N], positive downward: ρ · A_i · load_factor_i.
Eigen::VectorXd vertex_loads(const FormDiagram& form, const Eigen::VectorXd& z, LoadModel model,
                             double rho_N_per_m2);

}  // namespace masonry::gen
