#pragma once
// Pictures and files of the form-diagram stage (paper §4): the cross field, Γ+ in plan, and
// Γ+ in the neutral JSON format of shared/peer-cases.
#include <string>
#include <vector>

#include "generator/form/form_generate.h"

namespace masonry::gen {

/// The cross field on the domain mesh: crosses, singularities with their indices, hard and
/// soft constrained regions shaded, creases.
std::string field_svg(const Domain& domain, const GeneratedForm& g);
/// Γ+ in plan: edges (supported dashed, open orange), non-quad faces shaded, supports, and the
/// traced streamlines underneath.
std::string form_plan_svg(const Domain& domain, const FormDiagram& form, const std::vector<Polyline2>& streamlines);

/// Neutral form-diagram JSON (the format of shared/peer-cases; read_form_diagram_json reads it).
std::string form_diagram_json(const FormDiagram& form, const std::vector<double>& heights);

}  // namespace masonry::gen
