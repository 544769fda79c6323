#include "generator/io/targets.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <muParser.h>

#include <assimp/Importer.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

namespace fs = std::filesystem;

class ExpressionField final : public HeightField {
 public:
  explicit ExpressionField(const std::string& expr) {
    try {
      parser_.DefineVar("x", &x_);
      parser_.DefineVar("y", &y_);
      parser_.DefineConst("pi", M_PI);
      parser_.SetExpr(expr);
      const auto used = parser_.GetUsedVar();
      for (const auto& [name, ptr] : used)
        if (name != "x" && name != "y") throw InvalidInput("unknown variable '" + name + "' (only x and y)");
      (void)parser_.Eval();
    } catch (const mu::Parser::exception_type& e) {
      throw InvalidInput("expression '" + expr + "': " + e.GetMsg());
    }
  }
  double height(double x, double y) const override {
    x_ = x;
    y_ = y;
    try {
      return parser_.Eval();
    } catch (const mu::Parser::exception_type& e) {
      throw InvalidInput("expression evaluation failed: " + e.GetMsg());
    }
  }

 private:
  mutable double x_ = 0.0, y_ = 0.0;
  mutable mu::Parser parser_;
};

}  // namespace

std::shared_ptr<HeightField> make_expression_field(const std::string& expression) {
  return std::make_shared<ExpressionField>(expression);
}

LoadedMesh load_mesh(const std::string& path, const std::string& where) {
  if (!fs::exists(path)) throw IoError(where + ": cannot open mesh file '" + path + "'");
  Assimp::Importer importer;
  const aiScene* sc = importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);  // validate first: a truncated file must not reach the other steps
  if (!sc || !sc->mRootNode || sc->mNumMeshes == 0)
    throw InvalidInput(where + ": cannot read mesh '" + path + "': " + importer.GetErrorString());
  LoadedMesh m;
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  for (unsigned k = 0; k < sc->mNumMeshes; ++k) {
    const aiMesh* mesh = sc->mMeshes[k];
    const int base = static_cast<int>(v.size());
    for (unsigned i = 0; i < mesh->mNumVertices; ++i)
      v.emplace_back(mesh->mVertices[i].x, mesh->mVertices[i].y, mesh->mVertices[i].z);
    for (unsigned i = 0; i < mesh->mNumFaces; ++i) {
      const aiFace& face = mesh->mFaces[i];
      if (face.mNumIndices != 3) continue;  // points and lines
      f.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                     base + static_cast<int>(face.mIndices[2]));
    }
  }
  // Weld vertices closer than 1e-7 of the bounding-box diagonal (duplicated vertices across
  // meshes or seams, triangle soups, jittered exports): grid hash with that cell size.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& x : v)
    if (x.allFinite()) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double tol = v.empty() || !(hi - lo).allFinite() ? 0.0 : 1e-7 * (hi - lo).norm();
  std::map<std::array<long long, 3>, std::vector<int>> grid;
  std::vector<int> remap(v.size());
  std::vector<Eigen::Vector3d> uv;
  auto cell = [&](const Eigen::Vector3d& x) {
    std::array<long long, 3> c{};
    for (int k = 0; k < 3; ++k) c[size_t(k)] = tol > 0 ? static_cast<long long>(std::floor((x[k] - lo[k]) / tol)) : 0;
    return c;
  };
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].allFinite()) {  // kept as is: make_mesh_field rejects it with its own message
      remap[i] = static_cast<int>(uv.size());
      uv.push_back(v[i]);
      continue;
    }
    const auto c = cell(v[i]);
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (int u : it->second)
            if ((uv[size_t(u)] - v[i]).norm() <= tol) {
              found = u;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(uv.size());
      uv.push_back(v[i]);
      grid[c].push_back(found);
    }
    remap[i] = found;
  }
  m.V.resize(static_cast<Eigen::Index>(uv.size()), 3);
  for (size_t i = 0; i < uv.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = uv[i].transpose();
  std::vector<Eigen::Vector3i> kept;
  for (auto t : f) {
    for (int k = 0; k < 3; ++k) t[k] = remap[t[k]];
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) kept.push_back(t);
  }
  if (kept.empty()) throw InvalidInput(where + ": mesh '" + path + "' has no triangles");
  {
    const double diag = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
    if (plane_deviation(m.V) <= 1e-9 * diag)
      throw InvalidInput(where + ": mesh '" + path + "' is planar (" + std::to_string(kept.size()) + " triangles, " +
                         std::to_string(m.V.rows()) + " vertices in one plane): a masonry vault under vertical loads needs curvature");
  }
  m.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = kept[i].transpose();
  return m;
}

}  // namespace masonry::gen
