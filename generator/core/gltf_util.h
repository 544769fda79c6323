#pragma once
// glTF building helpers shared by the block export (generator) and the recorded collapse
// sequences (sim). Header-only; the including target links TinyGLTF::TinyGLTF.
//
// Frames: the toolkit computes in metres with +Z up (plan = x, y). glTF is +Y up, metres,
// right-handed, so every position, normal, translation, rotation and animation key written
// through these helpers goes through to_gltf: (x, y, z) -> (x, z, -y), the rotation by -90 deg
// about x (a proper rotation: handedness and face winding are kept). The plan's +y axis
// becomes glTF's -z ("forward" in three.js and Blender's glTF importer).
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "generator/core/block.h"
#include "generator/core/errors.h"

namespace masonry::gen::gltf {

/// Point or direction of the toolkit's Z-up frame in glTF's Y-up frame.
inline Eigen::Vector3d to_gltf(const Eigen::Vector3d& p) { return {p.x(), p.z(), -p.y()}; }
/// Rotation of the Z-up frame expressed in the Y-up frame: r q r^-1, r = the axis change.
inline Eigen::Quaterniond to_gltf(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond r(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  return r * q * r.conjugate();
}
/// Node translation (glTF frame) of a point of the Z-up frame.
inline std::vector<double> translation(const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = to_gltf(p);
  return {q.x(), q.y(), q.z()};
}

// Appends raw bytes to buffer 0 (4-byte aligned) and returns the new buffer view.
inline int add_view(tinygltf::Model& m, const void* data, size_t bytes, int target) {
  auto& buf = m.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  const size_t off = buf.size();
  buf.resize(off + bytes);
  std::memcpy(buf.data() + off, data, bytes);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = off;
  v.byteLength = bytes;
  if (target) v.target = target;
  m.bufferViews.push_back(v);
  return static_cast<int>(m.bufferViews.size() - 1);
}

inline int add_accessor(tinygltf::Model& m, int view, int component, int type, size_t count, std::vector<double> mn = {},
                 std::vector<double> mx = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(mn);
  a.maxValues = std::move(mx);
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size() - 1);
}

// Flat-shaded triangle mesh of a block (Z-up frame), vertices relative to `origin`, written in
// the glTF frame (to_gltf). material < 0: none (collision meshes referenced by physics only).
inline int add_block_mesh(tinygltf::Model& m, const gen::Block& b, const Eigen::Vector3d& origin, int material) {
  std::vector<float> pos, nrm;
  for (const auto& f : b.faces) {
    Eigen::Vector3d n = newell_normal(b.vertices, f);
    n = to_gltf(n.normalized());
    for (size_t k = 1; k + 1 < f.size(); ++k)
      for (int c : {f[0], f[k], f[k + 1]}) {
        const Eigen::Vector3d p = to_gltf(b.vertices.row(c).transpose() - origin);
        for (int i = 0; i < 3; ++i) pos.push_back(static_cast<float>(p[i])), nrm.push_back(static_cast<float>(n[i]));
      }
  }
  std::vector<double> mn(3, 1e300), mx(3, -1e300);
  for (size_t i = 0; i < pos.size(); ++i) mn[i % 3] = std::min(mn[i % 3], double(pos[i])), mx[i % 3] = std::max(mx[i % 3], double(pos[i]));
  const size_t count = pos.size() / 3;
  const int pa = add_accessor(m, add_view(m, pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                              TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, count, mn, mx);
  const int na = add_accessor(m, add_view(m, nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                              TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, count);
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = pa;
  prim.attributes["NORMAL"] = na;
  if (material >= 0) prim.material = material;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  return static_cast<int>(m.meshes.size() - 1);
}

// One mesh with a primitive per block of `parts` (a fixed springer drawn as its pieces).
inline int add_blocks_mesh(tinygltf::Model& m, const std::vector<const gen::Block*>& parts, const Eigen::Vector3d& origin,
                           int material) {
  const int first = add_block_mesh(m, *parts.at(0), origin, material);
  for (size_t k = 1; k < parts.size(); ++k) {
    add_block_mesh(m, *parts[k], origin, material);
    m.meshes[size_t(first)].primitives.push_back(m.meshes.back().primitives.front());
    m.meshes.pop_back();
  }
  return first;
}

inline int add_material(tinygltf::Model& m, const std::string& name, double r, double g, double b) {
  tinygltf::Material mat;
  mat.name = name;
  mat.pbrMetallicRoughness.baseColorFactor = {r, g, b, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.9;
  m.materials.push_back(mat);
  return static_cast<int>(m.materials.size() - 1);
}

/// Adds `scene` as the default scene and returns the model as binary glTF. \throws IoError.
inline std::string write_glb(tinygltf::Model& m, const tinygltf::Scene& scene) {
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true)) throw IoError("glTF writer failed");
  return out.str();
}

}  // namespace masonry::gen::gltf
