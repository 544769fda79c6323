#include "sim/recording_io.h"

#include "generator/io/gltf_util.h"

#include <stb/stb_image_write.h>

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
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true)) throw IoError("glTF writer failed");
  return out.str();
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
    std::vector<unsigned char> img(static_cast<size_t>(width) * height * 3, 255);
    std::vector<double> depth(static_cast<size_t>(width) * height, 1e300);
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
        for (size_t t = 1; t + 1 < s.size(); ++t) {  // fan triangles, barycentric fill
          const Eigen::Vector3d A = s[0], B = s[t], C = s[t + 1];
          const double area = (B.x() - A.x()) * (C.y() - A.y()) - (C.x() - A.x()) * (B.y() - A.y());
          if (std::abs(area) < 1e-12) continue;
          const int x0 = std::max(0, static_cast<int>(std::floor(std::min({A.x(), B.x(), C.x()}))));
          const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({A.x(), B.x(), C.x()}))));
          const int y0 = std::max(0, static_cast<int>(std::floor(std::min({A.y(), B.y(), C.y()}))));
          const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({A.y(), B.y(), C.y()}))));
          for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
              const double px = x + 0.5, py = y + 0.5;
              const double l1 = ((C.x() - B.x()) * (py - B.y()) - (px - B.x()) * (C.y() - B.y())) / area;
              const double l2 = ((A.x() - C.x()) * (py - C.y()) - (px - C.x()) * (A.y() - C.y())) / area;
              const double l3 = 1 - l1 - l2;
              if (l1 < 0 || l2 < 0 || l3 < 0) continue;
              const double d = l1 * A.z() + l2 * B.z() + l3 * C.z();
              const size_t i = static_cast<size_t>(y) * width + x;
              if (d >= depth[i]) continue;
              depth[i] = d;
              for (int ch = 0; ch < 3; ++ch) img[3 * i + ch] = static_cast<unsigned char>(255 * std::clamp(c[ch], 0.0, 1.0));
            }
        }
      }
    };
    for (const auto& b : a.supports) draw(b, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), {0.55, 0.55, 0.58});
    for (size_t b = 0; b < a.blocks.size(); ++b)
      draw(a.blocks[b], fr.rotation[b], rec.initial_centroid[b], fr.position[b], {0.85, 0.74, 0.58});
    std::string png;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) { static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size); },
        &png, width, height, 3, img.data(), width * 3);
    out.push_back(std::move(png));
  }
  return out;
}

}  // namespace masonry::sim
