#include "masonry/sim/recording_io.h"

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <cstdio>
#include <cstring>
#include <sstream>

namespace masonry::sim {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// Appends raw bytes to buffer 0 (4-byte aligned) and returns the new buffer view.
int add_view(tinygltf::Model& m, const void* data, size_t bytes, int target) {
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

int add_accessor(tinygltf::Model& m, int view, int component, int type, size_t count, std::vector<double> mn = {},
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

// Flat-shaded triangle mesh of a block, vertices relative to `origin`.
int add_block_mesh(tinygltf::Model& m, const gen::Block& b, const Eigen::Vector3d& origin, int material) {
  std::vector<float> pos, nrm;
  for (const auto& f : b.faces) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < f.size(); ++k)
      n += Eigen::Vector3d(b.vertices.row(f[k])).cross(Eigen::Vector3d(b.vertices.row(f[(k + 1) % f.size()])));
    n.normalize();
    for (size_t k = 1; k + 1 < f.size(); ++k)
      for (int c : {f[0], f[k], f[k + 1]}) {
        const Eigen::Vector3d p = b.vertices.row(c).transpose() - origin;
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
  prim.material = material;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  return static_cast<int>(m.meshes.size() - 1);
}

int add_material(tinygltf::Model& m, const std::string& name, double r, double g, double b) {
  tinygltf::Material mat;
  mat.name = name;
  mat.pbrMetallicRoughness.baseColorFactor = {r, g, b, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.9;
  m.materials.push_back(mat);
  return static_cast<int>(m.materials.size() - 1);
}

}  // namespace

std::string recording_csv(const Recording& rec) {
  std::ostringstream s;
  s << "time_s,block,x,y,z,qx,qy,qz,qw\n";
  for (const auto& f : rec.frames)
    for (size_t b = 0; b < f.position.size(); ++b) {
      const auto& p = f.position[b];
      const auto& q = f.rotation[b];
      s << num(f.time_s) << "," << b << "," << num(p.x()) << "," << num(p.y()) << "," << num(p.z()) << ","
        << num(q.x()) << "," << num(q.y()) << "," << num(q.z()) << "," << num(q.w()) << "\n";
    }
  return s.str();
}

std::string recording_json(const Recording& rec) {
  std::ostringstream s;
  s << "{\"format\": \"masonry-sequence/1\", \"frames\": [";
  for (size_t i = 0; i < rec.frames.size(); ++i) {
    const auto& f = rec.frames[i];
    s << (i ? ",\n" : "\n") << "{\"t\": " << num(f.time_s) << ", \"blocks\": [";
    for (size_t b = 0; b < f.position.size(); ++b) {
      const auto& p = f.position[b];
      const auto& q = f.rotation[b];
      s << (b ? ", " : "") << "[" << num(p.x()) << ", " << num(p.y()) << ", " << num(p.z()) << ", " << num(q.x()) << ", "
        << num(q.y()) << ", " << num(q.z()) << ", " << num(q.w()) << "]";
    }
    s << "]}";
  }
  s << "\n]}\n";
  return s.str();
}

std::string recording_glb(const Assembly& a, const Recording& rec) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "masonry";
  m.buffers.emplace_back();
  const int stone = add_material(m, "block", 0.78, 0.70, 0.58);
  const int ground = add_material(m, "support", 0.45, 0.45, 0.48);
  tinygltf::Scene scene;
  std::vector<int> block_nodes;
  for (size_t b = 0; b < a.blocks.size(); ++b) {
    const gen::MassProperties mp = gen::mass_properties(a.blocks[b]);
    tinygltf::Node n;
    n.name = "block_" + std::to_string(b);
    n.mesh = add_block_mesh(m, a.blocks[b], mp.centroid, stone);
    n.translation = {mp.centroid.x(), mp.centroid.y(), mp.centroid.z()};
    tinygltf::Value::Object extras;
    extras["id"] = tinygltf::Value(static_cast<int>(b));
    extras["volume_m3"] = tinygltf::Value(mp.volume);
    extras["mass_kg"] = tinygltf::Value(mp.volume * a.density_kg_m3);
    extras["friction"] = tinygltf::Value(a.friction);
    n.extras = tinygltf::Value(extras);
    m.nodes.push_back(n);
    block_nodes.push_back(static_cast<int>(m.nodes.size() - 1));
    scene.nodes.push_back(block_nodes.back());
  }
  for (size_t s = 0; s < a.supports.size(); ++s) {
    tinygltf::Node n;
    n.name = "support_" + std::to_string(s);
    n.mesh = add_block_mesh(m, a.supports[s], Eigen::Vector3d::Zero(), ground);
    tinygltf::Value::Object extras;
    extras["static"] = tinygltf::Value(true);
    n.extras = tinygltf::Value(extras);
    m.nodes.push_back(n);
    scene.nodes.push_back(static_cast<int>(m.nodes.size() - 1));
  }
  if (!rec.frames.empty()) {
    std::vector<float> times;
    for (const auto& f : rec.frames) times.push_back(static_cast<float>(f.time_s - rec.frames.front().time_s));
    const int ta = add_accessor(m, add_view(m, times.data(), times.size() * 4, 0), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                TINYGLTF_TYPE_SCALAR, times.size(), {double(times.front())}, {double(times.back())});
    tinygltf::Animation anim;
    anim.name = "collapse";
    for (size_t b = 0; b < a.blocks.size(); ++b) {
      std::vector<float> tr, rot;
      for (const auto& f : rec.frames) {
        for (int i = 0; i < 3; ++i) tr.push_back(static_cast<float>(f.position[b][i]));
        const auto& q = f.rotation[b];
        for (double c : {q.x(), q.y(), q.z(), q.w()}) rot.push_back(static_cast<float>(c));
      }
      const int tra = add_accessor(m, add_view(m, tr.data(), tr.size() * 4, 0), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                   TINYGLTF_TYPE_VEC3, rec.frames.size());
      const int rota = add_accessor(m, add_view(m, rot.data(), rot.size() * 4, 0), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                    TINYGLTF_TYPE_VEC4, rec.frames.size());
      for (int k = 0; k < 2; ++k) {
        tinygltf::AnimationSampler sm;
        sm.input = ta;
        sm.output = k == 0 ? tra : rota;
        sm.interpolation = "LINEAR";
        anim.samplers.push_back(sm);
        tinygltf::AnimationChannel ch;
        ch.sampler = static_cast<int>(anim.samplers.size() - 1);
        ch.target_node = block_nodes[b];
        ch.target_path = k == 0 ? "translation" : "rotation";
        anim.channels.push_back(ch);
      }
    }
    m.animations.push_back(anim);
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true)) throw std::runtime_error("glTF writer failed");
  return out.str();
}

}  // namespace masonry::sim
