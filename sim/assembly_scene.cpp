#include "sim/assembly_scene.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "generator/core/errors.h"
#include "generator/core/json_reader.h"
#include "generator/core/limits.h"

namespace masonry::sim {
namespace {

using Json = nlohmann::json;

using Reader = JsonReader;

SimulationSpec read_simulation(const Json& j, const Reader& r) {
  SimulationSpec spec;
  const Json sim = j.value("simulation", Json::object());
  if (!sim.is_object()) r.fail("/simulation", "expected an object");
  r.known(sim, "/simulation",
          {"preset", "friction", "time_step", "iterations", "gravity_ramp", "ramp_damping", "settle", "formwork_lower",
           "formwork_strike", "collapse_displacement", "load_rate", "max_load_factor", "tilt_rate", "max_tilt",
           "sleeping", "margin", "friction_anchors", "protocol", "load_block", "sample_rate", "aftermath", "quasi_static_release", "convex_tolerance", "verdict_after_ramp", "max_ramp_settlement", "supported_blocks", "sat_cache", "sat_bound_apart", "settle_rest_window", "friction_model", "contact_stiffness", "contact_damping", "line_contacts"});
  try {
    spec.settings = preset(r.str(sim, "preset", "/simulation", "screening"));
  } catch (const InvalidInput& e) {
    r.fail("/simulation/preset", e.what());
  }
  auto& s = spec.settings;
  const std::string P = "/simulation";
  spec.friction = r.num(sim, "friction", P, spec.friction, 0.0, 10.0);
  s.world.time_step_s = r.num(sim, "time_step", P, s.world.time_step_s, 0.0, 0.1, true);
  s.world.solver_iterations = r.integer(sim, "iterations", P, s.world.solver_iterations, 1, 10000);
  s.gravity_ramp_s = r.num(sim, "gravity_ramp", P, s.gravity_ramp_s, 0.0, 1e4, true);
  s.ramp_damping = r.num(sim, "ramp_damping", P, s.ramp_damping, 0.0, 1e4);
  s.settle_s = r.num(sim, "settle", P, s.settle_s, 0.0, 1e5);
  s.settle_rest_window_s = r.num(sim, "settle_rest_window", P, s.settle_rest_window_s, 0.0, 1e5);
  s.formwork_lower_s = r.num(sim, "formwork_lower", P, s.formwork_lower_s, 0.0, 1e4);
  s.formwork_strike = r.num(sim, "formwork_strike", P, s.formwork_strike, 0.0, 1.0);
  s.collapse_displacement = r.num(sim, "collapse_displacement", P, s.collapse_displacement, 0.0, 1.0, true);
  s.load_rate = r.num(sim, "load_rate", P, s.load_rate, 0.0, 1e3, true);
  s.max_load_factor = r.num(sim, "max_load_factor", P, s.max_load_factor, 0.0, 1e4, true);
  s.tilt_rate = r.num(sim, "tilt_rate", P, s.tilt_rate, 0.0, 1e3, true);
  s.max_tilt = r.num(sim, "max_tilt", P, s.max_tilt, 0.0, 100.0, true);
  s.sample_rate_hz = r.num(sim, "sample_rate", P, s.sample_rate_hz, 0.0, 1e4, true);
  s.aftermath_s = r.num(sim, "aftermath", P, s.aftermath_s, 0.0, 1e4);
  s.world.sleeping = r.boolean(sim, "sleeping", P, s.world.sleeping);
  s.world.margin_m = r.num(sim, "margin", P, s.world.margin_m, 0.0, 1.0);
  s.world.friction_anchors = r.boolean(sim, "friction_anchors", P, s.world.friction_anchors);
  s.quasi_static_release = r.boolean(sim, "quasi_static_release", P, s.quasi_static_release);
  s.convex_tolerance = r.num(sim, "convex_tolerance", P, s.convex_tolerance, 0.0, 0.5);
  s.world.sat_cache_tolerance = r.num(sim, "sat_cache", P, s.world.sat_cache_tolerance, 0.0, 1e-2);
  s.world.sat_bound_apart = r.boolean(sim, "sat_bound_apart", P, s.world.sat_bound_apart);
  s.contact_stiffness = r.num(sim, "contact_stiffness", P, s.contact_stiffness, 0.0, 1e12);
  s.contact_damping_ratio = r.num(sim, "contact_damping", P, s.contact_damping_ratio, 0.0, 1e3);
  s.line_contacts = r.boolean(sim, "line_contacts", P, s.line_contacts);
  {
    const std::string fm = r.str(sim, "friction_model", P, s.world.disk_friction ? "disk" : "box");
    if (fm != "box" && fm != "disk") r.fail("/simulation/friction_model", "expected box or disk");
    s.world.disk_friction = fm == "disk";
  }
  spec.verdict_after_ramp_set = sim.contains("verdict_after_ramp");
  spec.supported_blocks = r.str(sim, "supported_blocks", P, spec.supported_blocks);
  if (spec.supported_blocks != "fixed" && spec.supported_blocks != "abutments")
    r.fail("/simulation/supported_blocks", "expected fixed or abutments");
  s.verdict_after_ramp = r.boolean(sim, "verdict_after_ramp", P, s.verdict_after_ramp);
  s.max_ramp_settlement = r.num(sim, "max_ramp_settlement", P, s.max_ramp_settlement, 0.0, 10.0, true);
  spec.protocol = r.str(sim, "protocol", P, spec.protocol);
  if (spec.protocol != "formwork" && spec.protocol != "point-load" && spec.protocol != "tilt")
    r.fail("/simulation/protocol", "expected formwork, point-load or tilt");
  spec.load_block = r.integer(sim, "load_block", P, -1, -1, 1000000);
  // the longest protocol (ramp, settle, then the load or tilt ramp to its cap, then the aftermath)
  const double longest = s.gravity_ramp_s + s.formwork_lower_s + s.settle_s +
                         std::max(s.max_load_factor / s.load_rate, s.max_tilt / s.tilt_rate) + s.aftermath_s;
  if (longest / s.world.time_step_s > kMaxSimulationSteps)
    r.fail("/simulation/time_step", "the longest protocol (" + std::to_string(longest) + " s simulated) would take " +
                                        std::to_string(longest / s.world.time_step_s) + " steps (at most " +
                                        std::to_string(static_cast<long long>(kMaxSimulationSteps)) + ")");
  if (longest * s.sample_rate_hz > kMaxRecordedFrames)
    r.fail("/simulation/sample_rate", "the longest protocol (" + std::to_string(longest) + " s simulated) would record " +
                                          std::to_string(longest * s.sample_rate_hz) + " frames (at most " +
                                          std::to_string(static_cast<long long>(kMaxRecordedFrames)) + ")");
  // gravity of the scene's material (also the fit's self-weight): the simulation's g
  if (j.contains("material") && j["material"].is_object()) {
    const double g = r.num(j["material"], "gravity", "/material", -s.world.gravity.z(), 0.0, 1e3, true);
    s.world.gravity = Eigen::Vector3d(0.0, 0.0, -g);
  }

  return spec;
}

}  // namespace

bool has_assembly(const std::string& text) {
  try {
    const Json j = parse_json(text, "<scene>");
    return j.is_object() && j.contains("assembly");
  } catch (const InvalidInput&) {
    return false;  // the scene's own parser reports the problem
  }
}

AssemblyScene parse_assembly_scene(const std::string& text, const std::string& path) {
  AssemblyScene sc;
  sc.path = path;
  const Reader r(path, &sc.warnings);
  Json j = r.parse_object(text);
  r.known(j, "", {"name", "description", "assembly", "material", "simulation"});
  sc.name = r.str(j, "name", "", "assembly");
  double density = 2000.0;
  if (j.contains("material")) {
    if (!j["material"].is_object()) r.fail("/material", "expected an object");
    r.known(j["material"], "/material", {"density", "thickness", "gravity"});
    density = r.num(j["material"], "density", "/material", density, 0.0, 1e6, true);
  }
  const SimulationSpec spec = read_simulation(j, r);
  sc.settings = spec.settings;
  sc.protocol = spec.protocol;
  sc.load_block = spec.load_block;
  const double friction = spec.friction;

  // assembly
  const Json& a = j["assembly"];
  if (!a.is_object() || a.size() != 1) r.fail("/assembly", "expected one of {arch}, {barrel}, {incline}, {stack}");
  sc.kind = a.begin().key();
  const Json& q = a.begin().value();
  const std::string A = "/assembly/" + sc.kind;
  if (!q.is_object()) r.fail(A, "expected an object");
  // the make_* functions name the parameter that is wrong, not the file: add the JSON path
  auto build = [&](auto make) -> Assembly {
    try {
      return make();
    } catch (const InvalidInput& e) {
      r.fail(A, e.what());
    }
    return {};
  };
  {
    if (sc.kind == "arch") {
      r.known(q, A, {"blocks", "radius", "thickness", "depth", "extrados_samples"});
      ArchParams p;
      p.blocks = r.integer(q, "blocks", A, p.blocks, 2, kMaxBlocks);
      p.radius = r.num(q, "radius", A, p.radius, 0.0, 1e4, true);
      p.thickness = r.num(q, "thickness", A, p.thickness, 0.0, 1e4, true);
      p.depth = r.num(q, "depth", A, p.depth, 0.0, 1e4, true);
      p.extrados_samples = r.integer(q, "extrados_samples", A, p.extrados_samples, 1, 64);
      if (p.thickness >= 2 * p.radius) r.fail(A + "/thickness", "must be below twice the radius");
      sc.assembly = build([&] { return make_arch(p, friction, density); });
    } else if (sc.kind == "barrel") {
      r.known(q, A, {"blocks", "rings", "radius", "thickness", "ring_depth"});
      BarrelParams p;
      p.blocks = r.integer(q, "blocks", A, p.blocks, 2, kMaxBlocks);
      p.rings = r.integer(q, "rings", A, p.rings, 1, kMaxBlocks);
      if (static_cast<long long>(p.blocks) * p.rings > kMaxBlocks)
        r.fail(A + "/rings", "blocks × rings = " + std::to_string(static_cast<long long>(p.blocks) * p.rings) + " (at most " +
                                 std::to_string(kMaxBlocks) + " blocks)");
      p.radius = r.num(q, "radius", A, p.radius, 0.0, 1e4, true);
      p.thickness = r.num(q, "thickness", A, p.thickness, 0.0, 1e4, true);
      p.ring_depth = r.num(q, "ring_depth", A, p.ring_depth, 0.0, 1e4, true);
      if (p.thickness >= 2 * p.radius) r.fail(A + "/thickness", "must be below twice the radius");
      sc.assembly = build([&] { return make_barrel(p, friction, density); });
    } else if (sc.kind == "incline") {
      r.known(q, A, {"angle_deg", "width", "height", "depth", "azimuth_deg"});
      InclineParams p;
      p.angle_deg = r.num(q, "angle_deg", A, p.angle_deg, 0.0, 89.0);
      p.azimuth_deg = r.num(q, "azimuth_deg", A, p.azimuth_deg, -360.0, 360.0);
      p.width = r.num(q, "width", A, p.width, 0.0, 1e4, true);
      p.height = r.num(q, "height", A, p.height, 0.0, 1e4, true);
      p.depth = r.num(q, "depth", A, p.depth, 0.0, 1e4, true);
      sc.assembly = build([&] { return make_incline(p, friction, density); });
    } else if (sc.kind == "stack") {
      r.known(q, A, {"blocks", "length", "height", "depth", "overhang_fraction"});
      StackParams p;
      p.blocks = r.integer(q, "blocks", A, p.blocks, 1, kMaxBlocks);
      p.length = r.num(q, "length", A, p.length, 0.0, 1e4, true);
      p.height = r.num(q, "height", A, p.height, 0.0, 1e4, true);
      p.depth = r.num(q, "depth", A, p.depth, 0.0, 1e4, true);
      p.overhang_fraction = r.num(q, "overhang_fraction", A, p.overhang_fraction, 0.0, 10.0);
      sc.assembly = build([&] { return make_stack(p, friction, density); });
    } else {
      r.fail("/assembly", "unknown assembly '" + sc.kind + "' (arch, barrel, incline, stack)");
    }
  }
  if (sc.load_block >= static_cast<int>(sc.assembly.blocks.size()))
    r.fail("/simulation/load_block", "out of range (the assembly has " + std::to_string(sc.assembly.blocks.size()) + " blocks)");
  return sc;
}

SimulationSpec parse_simulation(const std::string& text, const std::string& path, std::vector<std::string>* warnings) {
  std::vector<std::string> local;
  const Reader r(path, warnings ? warnings : &local);
  Json j = r.parse_object(text);
  return read_simulation(j, r);
}

}  // namespace masonry::sim
