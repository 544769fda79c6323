#include "generator/tna/loads.h"

#include <Eigen/Geometry>

namespace masonry::gen {

Eigen::VectorXd tributary_areas(const FormDiagram& form, const Eigen::VectorXd& z, LoadModel model) {
  const Eigen::Index n = form.vertices.rows();
  Eigen::VectorXd A = Eigen::VectorXd::Zero(n);
  auto point = [&](int i) {
    return Eigen::Vector3d(form.vertices(i, 0), form.vertices(i, 1), model == LoadModel::Surface ? z[i] : 0.0);
  };
  for (size_t f = 0; f < form.faces.size(); ++f) {
    if (!form.face_loaded[f]) continue;
    const auto& face = form.faces[f];
    const size_t k = face.size();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int v : face) c += point(v);
    c /= static_cast<double>(k);
    for (size_t a = 0; a < k; ++a) {
      const Eigen::Vector3d p = point(face[a]);
      const Eigen::Vector3d next = 0.5 * (p + point(face[(a + 1) % k]));
      const Eigen::Vector3d prev = 0.5 * (p + point(face[(a + k - 1) % k]));
      A[face[a]] += 0.5 * ((next - p).cross(c - p).norm() + (c - p).cross(prev - p).norm());
    }
  }
  return A;
}

Eigen::VectorXd vertex_loads(const FormDiagram& form, const Eigen::VectorXd& z, LoadModel model, double rho) {
  return rho * tributary_areas(form, z, model).cwiseProduct(form.load_factor);
}

}  // namespace masonry::gen
