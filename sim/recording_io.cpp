#include "sim/recording_io.h"

#include "generator/core/raster.h"
#include "generator/core/gltf_util.h"


#include <cstdio>
#include <cstring>
#include <array>
#include <map>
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

namespace {

// Unit arrow along -z with its tip at the origin (the point-load marker).
gen::Block load_arrow() {
  constexpr int n = 12;
  constexpr double cone_r = 0.12, cone_h = 0.35, shaft_r = 0.04;
  gen::Block b;
  b.vertices.resize(1 + 3 * n, 3);
  b.vertices.row(0) << 0, 0, 0;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    b.vertices.row(1 + k) << cone_r * std::cos(a), cone_r * std::sin(a), cone_h;
    b.vertices.row(1 + n + k) << shaft_r * std::cos(a), shaft_r * std::sin(a), cone_h;
    b.vertices.row(1 + 2 * n + k) << shaft_r * std::cos(a), shaft_r * std::sin(a), 1.0;
  }
  std::vector<int> cone_base, shaft_top;
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    b.faces.push_back({0, 1 + k1, 1 + k});
    b.faces.push_back({1 + n + k, 1 + n + k1, 1 + 2 * n + k1, 1 + 2 * n + k});
    cone_base.push_back(1 + k);
    shaft_top.push_back(1 + 2 * n + k);
  }
  b.faces.push_back(cone_base);
  b.faces.push_back(shaft_top);
  return b;
}

int float_accessor(tinygltf::Model& m, const std::vector<float>& v, int type, size_t count) {
  return add_accessor(m, add_view(m, v.data(), v.size() * 4, 0), TINYGLTF_COMPONENT_TYPE_FLOAT, type, count);
}

void add_channel(tinygltf::Animation& anim, int input, int output, int node, const char* path) {
  tinygltf::AnimationSampler sm;
  sm.input = input;
  sm.output = output;
  sm.interpolation = "LINEAR";
  anim.samplers.push_back(sm);
  tinygltf::AnimationChannel ch;
  ch.sampler = static_cast<int>(anim.samplers.size() - 1);
  ch.target_node = node;
  ch.target_path = path;
  anim.channels.push_back(ch);
}

// Edges a person sees as block outlines and joints: between faces whose planes differ by more
// than 20 degrees (not the diagonals of a triangulated face or of a gently curved extrados).
std::vector<std::array<int, 2>> feature_edges(const gen::Block& b) {
  std::map<std::pair<int, int>, std::vector<Eigen::Vector3d>> normals;
  for (const auto& f : b.faces) {
    Eigen::Vector3d n = gen::newell_normal(b.vertices, f);
    if (n.norm() > 0) n.normalize();
    for (size_t k = 0; k < f.size(); ++k) {
      const int u = f[k], v = f[(k + 1) % f.size()];
      normals[{std::min(u, v), std::max(u, v)}].push_back(n);
    }
  }
  std::vector<std::array<int, 2>> out;
  const double cos_min = std::cos(20.0 * M_PI / 180.0);
  for (const auto& [e, ns] : normals)
    if (ns.size() != 2 || ns[0].dot(ns[1]) < cos_min) out.push_back({e.first, e.second});
  return out;
}

// Frame k of `count` pictures: evenly spaced over the recording; with an aftermath, the first
// half of the pictures up to the collapse criterion and the rest over the aftermath (the last
// frame always included).
size_t frame_index(const Recording& rec, int count, int k) {
  const size_t n = rec.frames.size();
  if (count == 1) return n - 1;
  const int c = rec.collapse_frame;
  if (c <= 0 || size_t(c) >= n || count < 4) return (n - 1) * size_t(k) / size_t(count - 1);
  const int before = count / 2;
  if (k < before) return size_t(c - 1) * size_t(k) / size_t(before - 1);
  const int after = count - before;  // frames c ... n-1
  return size_t(c) + (n - 1 - size_t(c)) * size_t(k - before + 1) / size_t(after);
}

double top_offset(const gen::Block& b, const Eigen::Vector3d& centroid) {
  double z = -INFINITY;
  for (Eigen::Index v = 0; v < b.vertices.rows(); ++v) z = std::max(z, b.vertices(v, 2) - centroid.z());
  return z;
}

}  // namespace

std::string recording_glb(const Assembly& a, const Recording& rec) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "masonry";
  m.buffers.emplace_back();
  const int stone = add_material(m, "block", 0.78, 0.70, 0.58);
  const int ground = add_material(m, "support", 0.45, 0.45, 0.48);
  tinygltf::Scene scene;
  std::vector<int> block_nodes;
  auto push = [&](tinygltf::Node n) {
    m.nodes.push_back(std::move(n));
    scene.nodes.push_back(static_cast<int>(m.nodes.size() - 1));
    return static_cast<int>(m.nodes.size() - 1);
  };
  for (size_t b = 0; b < a.blocks.size(); ++b) {
    const gen::MassProperties mp = gen::mass_properties(a.blocks[b]);
    tinygltf::Node n;
    n.name = gen::block_name(a.block_id(b));
    n.mesh = add_block_mesh(m, a.blocks[b], mp.centroid, stone);
    n.translation = translation(mp.centroid);
    tinygltf::Value::Object extras;
    extras["id"] = tinygltf::Value(a.block_id(b));
    extras["volume_m3"] = tinygltf::Value(mp.volume);
    extras["mass_kg"] = tinygltf::Value(mp.volume * a.density_kg_m3);
    extras["friction"] = tinygltf::Value(a.friction);
    n.extras = tinygltf::Value(extras);
    block_nodes.push_back(push(std::move(n)));
  }
  // supports: the model's fixed blocks under their ids (all pieces of one block in one node),
  // abutments and ground as support_N
  std::map<int, std::vector<const gen::Block*>> fixed;
  for (size_t s = 0; s < a.supports.size(); ++s) {
    if (a.support_id(s) >= 0) {
      fixed[a.support_id(s)].push_back(&a.supports[s]);
      continue;
    }
    tinygltf::Node n;
    n.name = "support_" + std::to_string(s);
    n.mesh = add_block_mesh(m, a.supports[s], Eigen::Vector3d::Zero(), ground);
    tinygltf::Value::Object extras;
    extras["static"] = tinygltf::Value(true);
    n.extras = tinygltf::Value(extras);
    push(std::move(n));
  }
  for (const auto& [id, parts] : fixed) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double vol = 0;
    for (const gen::Block* p : parts) {
      const gen::MassProperties mp = gen::mass_properties(*p);
      c += mp.volume * mp.centroid, vol += mp.volume;
    }
    c /= vol;
    tinygltf::Node n;
    n.name = gen::block_name(id);
    n.mesh = add_blocks_mesh(m, parts, c, stone);
    n.translation = translation(c);
    tinygltf::Value::Object extras;
    extras["id"] = tinygltf::Value(id);
    extras["static"] = tinygltf::Value(true);
    extras["fixed"] = tinygltf::Value(true);
    extras["volume_m3"] = tinygltf::Value(vol);
    extras["mass_kg"] = tinygltf::Value(vol * a.density_kg_m3);
    n.extras = tinygltf::Value(extras);
    push(std::move(n));
  }
  const bool loaded = rec.load_block >= 0 && size_t(rec.load_block) < a.blocks.size() && !rec.frames.empty();
  int load_node = -1;
  double top = 0, max_load = 0;
  if (loaded) {
    for (const auto& f : rec.frames) max_load = std::max(max_load, f.load_N);
    const gen::Block& lb = a.blocks[size_t(rec.load_block)];
    top = top_offset(lb, gen::mass_properties(lb).centroid);
    tinygltf::Node n;
    n.name = "point_load";
    const int red = add_material(m, "load", 0.85, 0.1, 0.1);
    m.materials[size_t(red)].doubleSided = true;
    n.mesh = add_block_mesh(m, load_arrow(), Eigen::Vector3d::Zero(), red);
    n.translation = translation(rec.frames.front().position[size_t(rec.load_block)] + Eigen::Vector3d(0, 0, top));
    n.scale.assign(3, 1e-3 * 0.2 * a.span_m);
    tinygltf::Value::Object extras;
    tinygltf::Value::Array ts, ls;
    for (const auto& f : rec.frames) {
      ts.push_back(tinygltf::Value(f.time_s - rec.frames.front().time_s));
      ls.push_back(tinygltf::Value(f.load_N));
    }
    extras["kind"] = tinygltf::Value(std::string("point_load"));
    extras["block_id"] = tinygltf::Value(a.block_id(size_t(rec.load_block)));
    extras["weight_N"] = tinygltf::Value(rec.weight_N);
    extras["times_s"] = tinygltf::Value(ts);
    extras["load_N"] = tinygltf::Value(ls);
    extras["note"] = tinygltf::Value(std::string("arrow length proportional to the load (longest at the largest load)"));
    n.extras = tinygltf::Value(extras);
    load_node = push(std::move(n));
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
        const Eigen::Vector3d p = to_gltf(f.position[b]);
        for (int i = 0; i < 3; ++i) tr.push_back(static_cast<float>(p[i]));
        const Eigen::Quaterniond q = to_gltf(f.rotation[b]);
        for (double c : {q.x(), q.y(), q.z(), q.w()}) rot.push_back(static_cast<float>(c));
      }
      add_channel(anim, ta, float_accessor(m, tr, TINYGLTF_TYPE_VEC3, rec.frames.size()), block_nodes[b], "translation");
      add_channel(anim, ta, float_accessor(m, rot, TINYGLTF_TYPE_VEC4, rec.frames.size()), block_nodes[b], "rotation");
    }
    if (loaded) {
      const double len = 0.2 * a.span_m;
      std::vector<float> tr, sc;
      for (const auto& f : rec.frames) {
        const Eigen::Vector3d p = to_gltf(f.position[size_t(rec.load_block)] + Eigen::Vector3d(0, 0, top));
        for (int i = 0; i < 3; ++i) tr.push_back(static_cast<float>(p[i]));
        const double k = max_load > 0 ? len * std::max(1e-3, f.load_N / max_load) : 1e-3 * len;
        for (int i = 0; i < 3; ++i) sc.push_back(static_cast<float>(k));
      }
      add_channel(anim, ta, float_accessor(m, tr, TINYGLTF_TYPE_VEC3, rec.frames.size()), load_node, "translation");
      add_channel(anim, ta, float_accessor(m, sc, TINYGLTF_TYPE_VEC3, rec.frames.size()), load_node, "scale");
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
  // frame extent: the blocks over the whole recording (a collapse spreads them) that stay within
  // one characteristic length of their start, at most one initial extent beyond the initial
  // pose on each side (blocks that leave the scene are clipped)
  Eigen::Vector2d lo0(1e300, 1e300), hi0(-1e300, -1e300);
  for (const auto& b : a.blocks)
    for (Eigen::Index v = 0; v < b.vertices.rows(); ++v) {
      const Eigen::Vector3d q = view(b.vertices.row(v).transpose());
      lo0 = lo0.cwiseMin(q.head<2>()), hi0 = hi0.cwiseMax(q.head<2>());
    }
  Eigen::Vector2d lo = lo0, hi = hi0;
  auto in_scene = [&](const Frame& f, size_t b) {  // blocks that fell away do not widen the view
    return (f.position[b] - rec.initial_centroid[b]).norm() <= a.characteristic_length_m;
  };
  for (const Frame& f : rec.frames)
    for (size_t b = 0; b < a.blocks.size(); ++b)
      for (Eigen::Index v = 0; v < a.blocks[b].vertices.rows() && in_scene(f, b); ++v) {
        const Eigen::Vector3d q =
            view(f.position[b] + f.rotation[b] * (a.blocks[b].vertices.row(v).transpose() - rec.initial_centroid[b]));
        lo = lo.cwiseMin(q.head<2>()), hi = hi.cwiseMax(q.head<2>());
      }
  lo = lo.cwiseMax(lo0 - (hi0 - lo0)), hi = hi.cwiseMin(hi0 + (hi0 - lo0));
  const Eigen::Vector2d ext = hi - lo;
  lo -= 0.15 * ext, hi += 0.15 * ext;
  lo.y() -= 0.3 * ext.y();
  const double scale = width / (hi.x() - lo.x());
  const int height = std::max(16, static_cast<int>((hi.y() - lo.y()) * scale));
  const Eigen::Vector3d light = Eigen::Vector3d(-0.4, -0.8, 0.6).normalized();
  std::vector<std::vector<std::array<int, 2>>> block_edges, support_edges;
  for (const auto& b : a.blocks) block_edges.push_back(feature_edges(b));
  for (const auto& b : a.supports) support_edges.push_back(feature_edges(b));
  const bool loaded = rec.load_block >= 0 && size_t(rec.load_block) < a.blocks.size();
  double max_load = 0, top = 0;  // the load marker: the same for every frame
  if (loaded) {
    for (const auto& f : rec.frames) max_load = std::max(max_load, f.load_N);
    const gen::Block& lb = a.blocks[size_t(rec.load_block)];
    top = top_offset(lb, gen::mass_properties(lb).centroid);
  }
  const gen::Block arrow = load_arrow();
  for (int k = 0; k < count; ++k) {
    const size_t fi = frame_index(rec, count, k);
    const Frame& fr = rec.frames[fi];
    raster::Image img(width, height, 255);
    const double bias = 2e-3 * (hi - lo).maxCoeff();
    auto draw = [&](const gen::Block& b, const Eigen::Quaterniond& q, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                    const Eigen::Vector3d& colour, double size = 1.0, const std::vector<std::array<int, 2>>* edges = nullptr) {
      auto screen = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector3d q2 = view(p);
        return Eigen::Vector3d((q2.x() - lo.x()) * scale, (hi.y() - q2.y()) * scale, q2.z());
      };
      for (const auto& f : b.faces) {
        std::vector<Eigen::Vector3d> w;
        for (int v : f) w.push_back(to + q * (size * (b.vertices.row(v).transpose() - from)));
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < w.size(); ++i) n += w[i].cross(w[(i + 1) % w.size()]);
        if (n.norm() <= 0) continue;
        n.normalize();
        const double shade = 0.3 + 0.7 * std::abs(n.dot(light));
        const Eigen::Vector3d c = colour * std::clamp(shade, 0.2, 1.0);
        std::vector<Eigen::Vector3d> s;
        for (const auto& p : w) s.push_back(screen(p));
        for (size_t t = 1; t + 1 < s.size(); ++t) raster::fill_triangle(img, s[0], s[t], s[t + 1], c);  // fan
      }
      if (!edges) return;
      for (const auto& [u, v] : *edges) {  // joints and outlines
        const Eigen::Vector3d p0 = to + q * (size * (b.vertices.row(u).transpose() - from));
        const Eigen::Vector3d p1 = to + q * (size * (b.vertices.row(v).transpose() - from));
        raster::draw_line(img, screen(p0), screen(p1), {0.22, 0.2, 0.18}, bias, width >= 1000 ? 2.0 : 1.0);
      }
    };
    for (size_t s = 0; s < a.supports.size(); ++s)
      draw(a.supports[s], Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
           a.support_id(s) >= 0 ? Eigen::Vector3d(0.72, 0.66, 0.56) : Eigen::Vector3d(0.55, 0.55, 0.58), 1.0, &support_edges[s]);
    for (size_t b = 0; b < a.blocks.size(); ++b)
      draw(a.blocks[b], fr.rotation[b], rec.initial_centroid[b], fr.position[b], {0.85, 0.74, 0.58}, 1.0, &block_edges[b]);
    if (loaded && fr.load_N > 0 && in_scene(fr, size_t(rec.load_block))) {  // the point load (gone with its block when that fell away)
      const Eigen::Vector3d tip = fr.position[size_t(rec.load_block)] + Eigen::Vector3d(0, 0, top);
      draw(arrow, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), tip, {0.85, 0.1, 0.1},
           0.2 * a.span_m * std::max(0.05, fr.load_N / max_load));
    }
    std::string png = raster::encode_png(img);
    out.push_back(std::move(png));
  }
  return out;
}

}  // namespace masonry::sim
