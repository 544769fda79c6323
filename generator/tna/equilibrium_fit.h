#pragma once
// Best fit over networks in exact equilibrium (the default method of fit_thrust_network).
//
// The paper (§5.2) descends on the force densities w and re-projects Γ/Γ* onto reciprocity
// after every step; the projection is where unseen scenes fail (Dykstra stalls on zero-force
// families, the re-projected energy rises, the final w needs tension). Here the constraint is
// never left: for force densities w > 0 the free vertices of the network take the positions
// of the force-density method,
//     L_UU(w) x_U = -L_UB x_B,  L_UU(w) y_U = -L_UB y_B,  L_UU(w) z_U = p_U - L_UB z_B,
// so horizontal and vertical equilibrium hold to round-off (one Cholesky factorization, three
// refined solves) and compression (w > 0) holds by construction, w = exp(θ). The descent
// (Levenberg–Marquardt on θ: Gauss–Newton steps by matrix-free conjugate gradients, Jacobian
// products and adjoints three solves each; a step is kept only when E itself drops, so it
// never goes uphill) minimises the least-squares objective
//     E(θ) = Σ_U (z_u − H(x_u, y_u))² + α Σ_U |(x_u, y_u) − (x0_u, y0_u)|² + barriers + closure,
// the paper's height objective plus a plan term that keeps Γ near the input diagram (α =
// BestFitOptions::plan_weight); soft barriers for faces below half their reference area and
// unsupported edges below a quarter of their length (hard floors at 2 %: a collapsed face or
// edge leaves a vertex without load and no room for blocks); and an augmented-Lagrangian term
// that gives closed support groups (TnaTopology::closed_support_groups) zero net horizontal
// reaction, as the paper's single-valued Γ* does. Force densities stay within
// [1e-10, 1e2] × the mean of the scaled start: w → 0 is a zero-force edge, the upper bound keeps
// the thrust finite where H is flat. Γ moves where equilibrium needs it to (open edges bow
// inward); the reciprocal Γ* of the result is exact up to the closure residual (reported as
// ThrustNetwork::support_group_reaction).
// Loads p(x, y, z) are held fixed during a descent pass and refreshed between passes (with the
// closure multipliers); at the end they are made the loads of the final surface with the
// thrust scale re-fitted each time (ThrustNetwork::load_mismatch keeps what is left).
#include <Eigen/Core>

#include "generator/tna/best_fit.h"

namespace masonry::gen {

/// E(w) of the equilibrium fit for fixed loads p (#V), with its gradient with respect to
/// θ = log w (#E_U) when `grad_log_w` is given; positions and heights of the network go to
/// `form_out` / `z_out` when given. Returns +inf when L_UU(w) is not SPD or Γ(w) folds (a face
/// changes orientation). With `face_reference_scale` > 0 the face terms are on, with reference
/// areas this many times the input face areas (the fit uses 1 and the areas at its start).
/// Exposed for tests (finite differences).
double equilibrium_fit_energy(const FormDiagram& form, const TnaTopology& topo, const HeightField& target,
                              const Eigen::VectorXd& w, const Eigen::VectorXd& p, double plan_weight,
                              Eigen::VectorXd* grad_log_w = nullptr, Eigen::MatrixX2d* form_out = nullptr,
                              Eigen::VectorXd* z_out = nullptr, double face_reference_scale = 0.0);

/// The whole §5 with the equilibrium method (see the file comment). Same contract as
/// fit_thrust_network.
ThrustNetwork fit_equilibrium_network(const FormDiagram& form, const TnaTopology& topo, const HeightField& target,
                                      const BestFitOptions& options, const Progress& progress);

}  // namespace masonry::gen
