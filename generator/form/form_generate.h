#pragma once
// The structurally-informed form diagram (paper §4): stages 1-4 wired together.
// domain mesh (with creases and support polylines as constraints) → heuristics → cross field
// → field-aligned remeshing → Γ+ with supports applied.
#include <memory>
#include <string>
#include <vector>

#include "generator/form/cross_field.h"
#include "generator/form/domain_mesh.h"
#include "generator/form/flow.h"
#include "generator/tna/form_diagram.h"
#include "generator/core/height_field.h"
#include "generator/form/remesh.h"

namespace masonry::gen {

struct FormGenerateOptions {
  int target_vertices = 500;   ///< Γ+ vertex count (held within remesh.tolerance)
  int domain_vertices = 10000; ///< minimum domain-mesh samples
  FlowOptions flow;
  CrossFieldOptions field;     ///< field.spacing is set from the output spacing
  RemeshOptions remesh;        ///< remesh.target_vertices is set from target_vertices
};

struct GeneratedForm {
  FormDiagram form;            ///< Γ+ with supports marked (not yet prepared)
  DomainMesh mesh;
  FieldConstraints constraints;
  CrossField field;
  CreaseDetection creases;
  RemeshResult remesh;
  std::vector<char> mesh_supported;   ///< per domain-mesh vertex
  int anticlastic_vertices = 0;       ///< domain-mesh vertices with a soft constraint
  int hard_vertices = 0;
  double time_mesh_s = 0, time_flow_s = 0, time_field_s = 0, time_remesh_s = 0, time_total_s = 0;
  std::vector<std::string> warnings;
};

/// \throws InvalidInput naming `where` (bad domain, supports, constraints, or no valid graph).
GeneratedForm generate_form_diagram(const Domain& domain, const HeightField& target,
                                    const std::vector<SupportSpec>& supports, const FormGenerateOptions& options,
                                    const std::string& where);

}  // namespace masonry::gen
