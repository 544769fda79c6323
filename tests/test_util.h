#pragma once
// Shared test helpers: data paths and the peer cases' extra fields.
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "generator/tna/form_diagram.h"

namespace masonry::test {

inline std::string data_path(const std::string& rel) { return std::string(MASONRY_TEST_DATA_DIR) + "/" + rel; }
inline std::string scene_path(const std::string& rel) { return std::string(MASONRY_SCENES_DIR) + "/" + rel; }

struct PeerCase {
  gen::FormDiagram form;
  gen::TnaTopology topo;
  nlohmann::json raw;
  Eigen::VectorXd q;            // per E_U edge of topo (NaN if the peer has none)
  Eigen::VectorXd reference_z;  // per vertex (empty if absent)
  size_t peer_edge_count = 0;
};

inline PeerCase load_peer(const std::string& name) {
  PeerCase pc;
  const std::string path = data_path("peer-cases/" + name + ".json");
  pc.form = gen::read_form_diagram_json(path);
  pc.topo = gen::prepare_form_diagram(pc.form, path);
  std::ifstream in(path);
  pc.raw = nlohmann::json::parse(in);
  const auto edges = pc.raw["edges"].get<std::vector<std::array<int, 2>>>();
  pc.peer_edge_count = edges.size();
  pc.q = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(pc.topo.edges.size()), NAN);
  if (pc.raw.contains("q")) {
    const auto q = pc.raw["q"].get<std::vector<double>>();
    std::map<std::pair<int, int>, double> by_pair;
    for (size_t e = 0; e < edges.size(); ++e)
      by_pair[{std::min(edges[e][0], edges[e][1]), std::max(edges[e][0], edges[e][1])}] = q[e];
    for (size_t e = 0; e < pc.topo.edges.size(); ++e) {
      const auto [a, b] = pc.topo.edges[e];
      auto it = by_pair.find({std::min(a, b), std::max(a, b)});
      if (it != by_pair.end()) pc.q[static_cast<Eigen::Index>(e)] = it->second;
    }
  }
  if (pc.raw.contains("reference_z")) {
    const auto z = pc.raw["reference_z"].get<std::vector<double>>();
    pc.reference_z = Eigen::Map<const Eigen::VectorXd>(z.data(), static_cast<Eigen::Index>(z.size()));
  }
  return pc;
}

inline const std::vector<std::string>& rhinovault_cases() {
  static const std::vector<std::string> c = {"examples_barrel_6",   "examples_creases_8",    "examples_cross_vault_6",
                                             "examples_dropdowns_5", "examples_holes_5",      "examples_lips_7",
                                             "examples_pillow_vault_5", "rhinovault_session"};
  return c;
}

}  // namespace masonry::test
