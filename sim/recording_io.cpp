#include "sim/recording_io.h"

#include "generator/core/raster.h"
#include "generator/core/gltf_util.h"


#include <cstdio>
#include <cstring>
#include <sstream>
#include "generator/core/errors.h"

namespace masonry::sim {
namespace {

using namespace gen::gltf;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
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
  return gen::gltf::write_glb(m, scene);
}

std::vector<std::string> recording_png_frames(const Assembly& a, const Recording& rec, int count, int width) {
  std::vector<std::string> out;
  if (rec.frames.empty() || count < 1) return out;
  // view: rotate about x so that we look from -y, raised by 20°; screen = (x, z'), depth = y'
  const double el = 20.0 * M_PI / 180.0;
  auto view = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(p.x(), std::cos(el) * p.z() + std::sin(el) * p.y(), std::cos(el) * p.y() - std::sin(el) * p.z());
  };
  // frame extent from the blocks' initial pose (collapsed blocks may leave it: clipped)
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& b : a.blocks)
    for (Eigen::Index v = 0; v < b.vertices.rows(); ++v) {
      const Eigen::Vector3d q = view(b.vertices.row(v).transpose());
      lo = lo.cwiseMin(q.head<2>()), hi = hi.cwiseMax(q.head<2>());
    }
  const Eigen::Vector2d ext = hi - lo;
  lo -= 0.15 * ext, hi += 0.15 * ext;
  lo.y() -= 0.3 * ext.y();
  const double scale = width / (hi.x() - lo.x());
  const int height = std::max(16, static_cast<int>((hi.y() - lo.y()) * scale));
  const Eigen::Vector3d light = Eigen::Vector3d(-0.4, -0.8, 0.6).normalized();
  for (int k = 0; k < count; ++k) {
    const size_t fi = count == 1 ? rec.frames.size() - 1 : (rec.frames.size() - 1) * k / (count - 1);
    const Frame& fr = rec.frames[fi];
    raster::Image img(width, height, 255);
    auto draw = [&](const gen::Block& b, const Eigen::Quaterniond& q, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                    const Eigen::Vector3d& colour) {
      for (const auto& f : b.faces) {
        std::vector<Eigen::Vector3d> w;
        for (int v : f) w.push_back(to + q * (b.vertices.row(v).transpose() - from));
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < w.size(); ++i) n += w[i].cross(w[(i + 1) % w.size()]);
        if (n.norm() <= 0) continue;
        n.normalize();
        const double shade = 0.3 + 0.7 * std::max(0.0, n.dot(light));
        const Eigen::Vector3d c = colour * std::clamp(shade, 0.2, 1.0);
        std::vector<Eigen::Vector3d> s;
        for (const auto& p : w) {
          const Eigen::Vector3d q2 = view(p);
          s.emplace_back((q2.x() - lo.x()) * scale, (hi.y() - q2.y()) * scale, q2.z());
        }
        for (size_t t = 1; t + 1 < s.size(); ++t) raster::fill_triangle(img, s[0], s[t], s[t + 1], c);  // fan
      }
    };
    for (const auto& b : a.supports) draw(b, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), {0.55, 0.55, 0.58});
    for (size_t b = 0; b < a.blocks.size(); ++b)
      draw(a.blocks[b], fr.rotation[b], rec.initial_centroid[b], fr.position[b], {0.85, 0.74, 0.58});
    std::string png = raster::encode_png(img);
    out.push_back(std::move(png));
  }
  return out;
}

}  // namespace masonry::sim
