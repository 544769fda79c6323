// read_form_diagram_json of form_diagram.h: the neutral JSON of shared/peer-cases.
#include <cmath>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "generator/core/errors.h"
#include "generator/core/input_file.h"
#include "generator/core/json_reader.h"
#include "generator/tna/form_diagram.h"

namespace masonry::gen {
namespace {

using Json = nlohmann::json;

template <class T>
T get_field(const Json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key)) throw InvalidInput(where + ": missing key '" + key + "'");
  try {
    return j.at(key).get<T>();
  } catch (const Json::exception& e) {
    throw InvalidInput(where + ": /" + key + ": wrong type (" + e.what() + ")");
  }
}

}  // namespace

FormDiagram read_form_diagram_json(const std::string& path) {
  const Json j = parse_json(read_input_file(path, "form diagram file", kMaxJsonFileBytes), path);  // the one reader's parser: depth limit, number range
  if (!j.is_object()) throw InvalidInput(path + ": form diagram must be a JSON object");
  const auto verts = get_field<std::vector<std::vector<double>>>(j, "vertices", path);
  const auto faces = get_field<std::vector<std::vector<int>>>(j, "faces", path);
  FormDiagram f;
  const int n = static_cast<int>(verts.size());
  f.vertices.resize(n, 2);
  f.support_z = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    if (verts[i].size() < 2 || verts[i].size() > 3)
      throw InvalidInput(path + ": /vertices/" + std::to_string(i) + ": expected [x, y] or [x, y, z]");
    f.vertices(i, 0) = verts[i][0];
    f.vertices(i, 1) = verts[i][1];
    if (verts[i].size() == 3) f.support_z[i] = verts[i][2];
    if (!std::isfinite(verts[i][0]) || !std::isfinite(verts[i][1]) || !std::isfinite(f.support_z[i]))
      throw InvalidInput(path + ": /vertices/" + std::to_string(i) + ": non-finite coordinate");
  }
  f.faces = faces;
  f.face_loaded.assign(faces.size(), 1);
  f.supported.assign(n, 0);
  f.pinned.assign(n, 0);
  f.load_factor = Eigen::VectorXd::Ones(n);
  auto index_list = [&](const char* key, int limit) {
    std::vector<int> v;
    if (j.contains(key)) v = get_field<std::vector<int>>(j, key, path);
    for (int x : v)
      if (x < 0 || x >= limit) throw InvalidInput(path + ": /" + key + ": index " + std::to_string(x) + " out of range");
    return v;
  };
  for (int s : index_list("supports", n)) f.supported[s] = f.pinned[s] = 1;
  for (int s : index_list("fixed", n)) f.pinned[s] = 1;
  for (int u : index_list("unloaded_faces", static_cast<int>(faces.size()))) f.face_loaded[u] = 0;
  // A prepared diagram closes each unsupported boundary run with an unloaded face (often a
  // degenerate, zero-area polygon on a straight run). Those faces are TNA bookkeeping, not
  // geometry: they are exactly our open-edge chains, which prepare_form_diagram derives.
  if (j.value("prepared", false)) {
    std::vector<std::vector<int>> kept;
    for (size_t k = 0; k < f.faces.size(); ++k)
      if (f.face_loaded[k]) kept.push_back(f.faces[k]);
    f.faces = std::move(kept);
    f.face_loaded.assign(f.faces.size(), 1);
  }
  if (j.contains("t")) {
    const auto t = get_field<std::vector<double>>(j, "t", path);
    if (static_cast<int>(t.size()) != n) throw InvalidInput(path + ": /t: expected one value per vertex");
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(t[i]) || t[i] < 0) throw InvalidInput(path + ": /t/" + std::to_string(i) + ": must be >= 0");
      f.load_factor[i] = t[i];
    }
  }
  return f;
}

}  // namespace masonry::gen
