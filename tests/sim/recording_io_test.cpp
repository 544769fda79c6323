// sim/recording_io.h: recorded sequences as files, read back by independent readers. The
// recording is synthetic (known translations and rotations, no simulation). Oracles: the
// recorded values themselves (CSV and JSON parse back to them, the GLB's animation channels end
// at the last recorded pose), hand-computed masses of box blocks (L · h · d · ρ), the PNG file
// format (signature, IHDR) decoded by stb_image, and the orthographic projection of a box
// (its pixel columns follow the recorded translation).
#include <gtest/gtest.h>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
#include <stb/stb_image.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "generator/core/block.h"
#include "sim/assemblies.h"
#include "sim/recording_io.h"

namespace masonry::sim {
namespace {

// glTF's frame: (x, y, z) of the toolkit is (x, z, -y)
Eigen::Vector3d yup(const Eigen::Vector3d& p) { return {p.x(), p.z(), -p.y()}; }

// A 3-block harmonic stack (boxes 1 x 0.4 x 0.2 m, 160 kg each at 2000 kg/m³) and one support.
Assembly stack() {
  StackParams p;
  p.blocks = 3;
  return make_stack(p);
}

// Frame k of n (t = 0.5 + 0.1 k): block b moves by k (0.01 (b + 1), 0.002, -0.003 b) and turns
// by 0.05 k (b + 1) rad about y.
Recording synthetic(const Assembly& a, int n = 5) {
  Recording r;
  for (const auto& b : a.blocks) r.initial_centroid.push_back(gen::mass_properties(b).centroid);
  for (int k = 0; k < n; ++k) {
    Frame f;
    f.time_s = 0.5 + 0.1 * k;
    for (size_t b = 0; b < a.blocks.size(); ++b) {
      f.position.push_back(r.initial_centroid[b] + k * Eigen::Vector3d(0.01 * (b + 1), 0.002, -0.003 * b));
      f.rotation.emplace_back(Eigen::AngleAxisd(0.05 * k * (b + 1), Eigen::Vector3d::UnitY()));
    }
    r.frames.push_back(f);
  }
  return r;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

const float* floats(const tinygltf::Model& m, int accessor) {
  const auto& acc = m.accessors[size_t(accessor)];
  const auto& view = m.bufferViews[size_t(acc.bufferView)];
  return reinterpret_cast<const float*>(m.buffers[size_t(view.buffer)].data.data() + view.byteOffset + acc.byteOffset);
}

uint32_t be32(const std::string& s, size_t at) {
  return (uint32_t(uint8_t(s[at])) << 24) | (uint32_t(uint8_t(s[at + 1])) << 16) | (uint32_t(uint8_t(s[at + 2])) << 8) |
         uint32_t(uint8_t(s[at + 3]));
}

}  // namespace

TEST(RecordingIo, CsvHasOneLinePerFrameAndBlock) {
  const Assembly a = stack();
  const Recording r = synthetic(a);
  const std::vector<std::string> lines = split(recording_csv(r), '\n');
  ASSERT_EQ(lines.size(), 1 + r.frames.size() * a.blocks.size());
  EXPECT_EQ(lines[0], "time_s,block,x,y,z,qx,qy,qz,qw");
  size_t row = 1;
  for (const auto& f : r.frames)
    for (size_t b = 0; b < a.blocks.size(); ++b, ++row) {
      const std::vector<std::string> c = split(lines[row], ',');
      ASSERT_EQ(c.size(), 9u) << lines[row];
      EXPECT_NEAR(std::stod(c[0]), f.time_s, 1e-9);
      EXPECT_EQ(std::stoul(c[1]), b);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::stod(c[2 + i]), f.position[b][i], 1e-8) << row;
      const Eigen::Quaterniond& q = f.rotation[b];
      EXPECT_NEAR(std::stod(c[5]), q.x(), 1e-9);
      EXPECT_NEAR(std::stod(c[6]), q.y(), 1e-9);
      EXPECT_NEAR(std::stod(c[7]), q.z(), 1e-9);
      EXPECT_NEAR(std::stod(c[8]), q.w(), 1e-9);
    }
  // no frames: the header only
  EXPECT_EQ(recording_csv(Recording{}), "time_s,block,x,y,z,qx,qy,qz,qw\n");
}

TEST(RecordingIo, JsonRoundTripsPositionsAndRotations) {
  const Assembly a = stack();
  const Recording r = synthetic(a, 4);
  const nlohmann::json j = nlohmann::json::parse(recording_json(r));
  EXPECT_EQ(j["format"], "masonry-sequence/1");
  ASSERT_EQ(j["frames"].size(), r.frames.size());
  for (size_t k = 0; k < r.frames.size(); ++k) {
    const auto& jf = j["frames"][k];
    EXPECT_NEAR(jf["t"].get<double>(), r.frames[k].time_s, 1e-9);
    ASSERT_EQ(jf["blocks"].size(), a.blocks.size());
    for (size_t b = 0; b < a.blocks.size(); ++b) {
      const auto v = jf["blocks"][b].get<std::vector<double>>();
      ASSERT_EQ(v.size(), 7u);
      const Eigen::Vector3d p(v[0], v[1], v[2]);
      EXPECT_LT((p - r.frames[k].position[b]).norm(), 1e-8) << k << "/" << b;
      const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // (w, x, y, z)
      EXPECT_LT(q.angularDistance(r.frames[k].rotation[b]), 1e-8) << k << "/" << b;
      EXPECT_NEAR(q.norm(), 1.0, 1e-8);
    }
  }
  EXPECT_TRUE(nlohmann::json::parse(recording_json(Recording{}))["frames"].empty());
}

TEST(RecordingIo, GlbLoadsWithNodesAndAnAnimationEndingAtTheLastPose) {
  const Assembly a = stack();
  const Recording r = synthetic(a, 6);
  const std::string glb = recording_glb(a, r);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(glb.data()),
                                          unsigned(glb.size())))
      << err;
  EXPECT_TRUE(err.empty()) << err;
  ASSERT_EQ(m.nodes.size(), a.blocks.size() + a.supports.size());
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_EQ(m.scenes[0].nodes.size(), m.nodes.size());
  for (size_t b = 0; b < a.blocks.size(); ++b) {
    const auto& n = m.nodes[b];
    EXPECT_EQ(n.name, gen::block_name(int(b)));  // no block_ids: block b is "B000b"
    EXPECT_EQ(n.extras.Get("id").GetNumberAsInt(), int(b));
    EXPECT_NEAR(n.extras.Get("volume_m3").GetNumberAsDouble(), 1.0 * 0.4 * 0.2, 1e-12);  // L · d · h
    EXPECT_NEAR(n.extras.Get("mass_kg").GetNumberAsDouble(), 160.0, 1e-9);
    // node origin at the block's centroid: the box centre
    const Eigen::Vector3d lo = a.blocks[b].vertices.colwise().minCoeff(), hi = a.blocks[b].vertices.colwise().maxCoeff();
    ASSERT_EQ(n.translation.size(), 3u);
    const Eigen::Vector3d c = yup(0.5 * (lo + hi));  // glTF: +Y up
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(n.translation[size_t(i)], c[i], 1e-12);
    // vertices relative to it reproduce the box's corners
    const auto& prim = m.meshes[size_t(n.mesh)].primitives[0];
    const auto& acc = m.accessors[size_t(prim.attributes.at("POSITION"))];
    const float* p = floats(m, prim.attributes.at("POSITION"));
    EXPECT_EQ(acc.count, 6u * 2u * 3u);  // six quads, two triangles each
    const Eigen::Vector3d glo = yup(lo).cwiseMin(yup(hi)), ghi = yup(lo).cwiseMax(yup(hi));
    for (size_t i = 0; i < acc.count; ++i)
      for (int k = 0; k < 3; ++k) {
        const double x = p[3 * i + size_t(k)] + n.translation[size_t(k)];
        EXPECT_TRUE(std::abs(x - glo[k]) < 1e-6 || std::abs(x - ghi[k]) < 1e-6) << x;
      }
  }
  for (size_t s = 0; s < a.supports.size(); ++s) {
    const auto& n = m.nodes[a.blocks.size() + s];
    EXPECT_EQ(n.name, "support_" + std::to_string(s));
    EXPECT_TRUE(n.extras.Get("static").Get<bool>());
  }
  // one animation, a translation and a rotation channel per block, keyed at t - t0
  ASSERT_EQ(m.animations.size(), 1u);
  const auto& anim = m.animations[0];
  EXPECT_EQ(anim.name, "collapse");
  ASSERT_EQ(anim.channels.size(), 2 * a.blocks.size());
  int translations = 0, rotations = 0;
  for (const auto& ch : anim.channels) {
    ASSERT_GE(ch.target_node, 0);
    ASSERT_LT(size_t(ch.target_node), a.blocks.size());
    const size_t b = size_t(ch.target_node);
    const auto& sm = anim.samplers[size_t(ch.sampler)];
    const auto& in = m.accessors[size_t(sm.input)];
    ASSERT_EQ(in.count, r.frames.size());
    const float* t = floats(m, sm.input);
    EXPECT_NEAR(t[0], 0.0, 1e-7);
    EXPECT_NEAR(t[in.count - 1], r.frames.back().time_s - r.frames.front().time_s, 1e-6);
    ASSERT_EQ(m.accessors[size_t(sm.output)].count, r.frames.size());
    const float* o = floats(m, sm.output);
    const size_t last = r.frames.size() - 1;
    if (ch.target_path == "translation") {
      ++translations;
      const Eigen::Vector3d want = yup(r.frames.back().position[b]), first = yup(r.frames.front().position[b]);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(o[3 * last + size_t(i)], want[i], 1e-6) << b;
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(o[size_t(i)], first[i], 1e-6) << b;
    } else {
      ASSERT_EQ(ch.target_path, "rotation");
      ++rotations;
      // the same rotation seen in the Y-up frame: it turns yup(v) into yup(R v) for any v
      const Eigen::Quaterniond want = r.frames.back().rotation[b];
      const Eigen::Quaterniond got(o[4 * last + 3], o[4 * last], o[4 * last + 1], o[4 * last + 2]);
      for (const Eigen::Vector3d& v : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0.3, -0.2, 0.9)})
        EXPECT_LT((got * yup(v) - yup(want * v)).norm(), 1e-6) << b;
    }
  }
  EXPECT_EQ(translations, int(a.blocks.size()));
  EXPECT_EQ(rotations, int(a.blocks.size()));
}

TEST(RecordingIo, GlbNamesBlocksByTheModelsIdsAndShowsThePointLoad) {
  Assembly a = stack();
  a.block_ids = {7, 3, 12};
  ASSERT_EQ(a.blocks.size(), a.block_ids.size());
  a.supports.push_back(gen::box_block({3, 0, 0}, {3.2, 0.4, 0.2}));  // a fixed springer as two pieces
  a.supports.push_back(gen::box_block({3.2, 0, 0}, {3.4, 0.4, 0.2}));
  a.support_ids.assign(a.supports.size(), -1);
  a.support_ids[a.supports.size() - 2] = a.support_ids[a.supports.size() - 1] = 9;
  Recording r = synthetic(a, 6);
  r.load_block = 2;
  r.weight_N = 640;
  for (size_t k = 0; k < r.frames.size(); ++k) r.frames[k].load_N = 100.0 * double(k);
  const std::string glb = recording_glb(a, r);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(glb.data()), unsigned(glb.size())));
  std::map<std::string, const tinygltf::Node*> by_name;
  for (const auto& n : m.nodes) by_name[n.name] = &n;
  for (size_t b = 0; b < a.blocks.size(); ++b) {
    ASSERT_TRUE(by_name.count(gen::block_name(a.block_ids[b]))) << b;
    EXPECT_EQ(by_name[gen::block_name(a.block_ids[b])]->extras.Get("id").GetNumberAsInt(), a.block_ids[b]);
  }
  ASSERT_TRUE(by_name.count("B0009"));  // both pieces in one static node under the block's id
  EXPECT_EQ(m.meshes[size_t(by_name["B0009"]->mesh)].primitives.size(), 2u);
  EXPECT_TRUE(by_name["B0009"]->extras.Get("static").Get<bool>());
  ASSERT_TRUE(by_name.count("point_load"));
  const auto& load = *by_name["point_load"];
  EXPECT_EQ(load.extras.Get("block_id").GetNumberAsInt(), 12);
  ASSERT_EQ(size_t(load.extras.Get("load_N").ArrayLen()), r.frames.size());
  EXPECT_DOUBLE_EQ(load.extras.Get("load_N").Get(3).GetNumberAsDouble(), 300.0);
  // the arrow follows the loaded block and grows with the load
  const int load_node = int(&load - m.nodes.data());
  int channels = 0;
  for (const auto& ch : m.animations.at(0).channels) {
    if (ch.target_node != load_node) continue;
    ++channels;
    const float* o = floats(m, m.animations[0].samplers[size_t(ch.sampler)].output);
    const size_t last = r.frames.size() - 1;
    if (ch.target_path == "scale") {
      EXPECT_LT(o[0], o[3 * last]);
      EXPECT_NEAR(o[3 * 3] / o[3 * last], 300.0 / 500.0, 1e-6);
    } else {
      ASSERT_EQ(ch.target_path, "translation");
      const Eigen::Vector3d p = yup(r.frames[last].position[2]);
      EXPECT_NEAR(o[3 * last], p.x(), 1e-6);
      EXPECT_GT(o[3 * last + 1], p.y());  // above the block (glTF up = +Y)
    }
  }
  EXPECT_EQ(channels, 2);
}

TEST(RecordingIo, GlbWithoutFramesHasNoAnimation) {
  const Assembly a = stack();
  const std::string glb = recording_glb(a, Recording{});
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(glb.data()),
                                          unsigned(glb.size())))
      << err;
  EXPECT_EQ(m.nodes.size(), a.blocks.size() + a.supports.size());
  EXPECT_TRUE(m.animations.empty());
}

TEST(RecordingIo, PngFramesAreCountValidPngsOfTheGivenWidth) {
  const Assembly a = stack();
  const Recording r = synthetic(a, 7);
  const int width = 160;
  const std::vector<std::string> png = recording_png_frames(a, r, 4, width);
  ASSERT_EQ(png.size(), 4u);
  const std::string signature("\x89PNG\r\n\x1a\n", 8);
  for (const auto& p : png) {
    ASSERT_GT(p.size(), 33u);
    EXPECT_EQ(p.substr(0, 8), signature);
    EXPECT_EQ(be32(p, 8), 13u);  // IHDR: the first chunk, 13 bytes
    EXPECT_EQ(p.substr(12, 4), "IHDR");
    EXPECT_EQ(be32(p, 16), uint32_t(width));
    const uint32_t height = be32(p, 20);
    EXPECT_GE(height, 16u);
    int w = 0, h = 0, ch = 0;
    unsigned char* px = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(p.data()), int(p.size()), &w, &h, &ch, 3);
    ASSERT_NE(px, nullptr) << stbi_failure_reason();
    EXPECT_EQ(w, width);
    EXPECT_EQ(uint32_t(h), height);
    stbi_image_free(px);
  }
  // the last frame is included: a single frame is the last one, as is the last of four
  const std::vector<std::string> one = recording_png_frames(a, r, 1, width);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], png.back());
  EXPECT_NE(png.front(), png.back());  // the blocks moved
  EXPECT_TRUE(recording_png_frames(a, Recording{}, 4, width).empty());
  EXPECT_TRUE(recording_png_frames(a, r, 0, width).empty());
}

TEST(RecordingIo, PngFramesFollowTheRecordedTranslation) {
  // One box x ∈ [0, 1] seen from -y (screen x = world x), translated by 0.1 in the second
  // frame. The picture spans the box over the whole recording, [0, 1.1], padded by 15 % of
  // that each side, [-0.165, 1.265]: scale = width / 1.43 px/m. Translated by dx, the stone
  // pixels span columns (0.165 + dx) · scale ... (1.165 + dx) · scale.
  Assembly a;
  a.blocks.push_back(gen::box_block({0, 0, 0}, {1, 0.2, 0.5}));
  Recording r;
  r.initial_centroid = {Eigen::Vector3d(0.5, 0.1, 0.25)};
  for (double dx : {0.0, 0.1}) {
    Frame f;
    f.time_s = dx;
    f.position = {r.initial_centroid[0] + Eigen::Vector3d(dx, 0, 0)};
    f.rotation = {Eigen::Quaterniond::Identity()};
    r.frames.push_back(f);
  }
  const int width = 286;
  const double scale = width / 1.43;
  const std::vector<std::string> png = recording_png_frames(a, r, 2, width);
  ASSERT_EQ(png.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const double dx = r.frames[size_t(k)].position[0].x() - 0.5;
    int w = 0, h = 0, ch = 0;
    unsigned char* px = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png[size_t(k)].data()),
                                              int(png[size_t(k)].size()), &w, &h, &ch, 3);
    ASSERT_NE(px, nullptr);
    int left = w, right = -1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const unsigned char* c = px + 3 * (size_t(y) * size_t(w) + size_t(x));
        if (c[0] != 255 || c[1] != 255 || c[2] != 255) left = std::min(left, x), right = std::max(right, x);
      }
    stbi_image_free(px);
    // outlines are drawn on the silhouette: one pixel either way on top of the fill's rounding
    EXPECT_NEAR(left, (0.165 + dx) * scale, 1.5) << "frame " << k;
    EXPECT_NEAR(right + 1, (1.165 + dx) * scale, 1.5) << "frame " << k;
  }
}

}  // namespace masonry::sim
