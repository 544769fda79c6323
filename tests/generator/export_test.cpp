// Exports opened by their consumers: GLB by tinygltf, STL and 3MF by assimp; same input gives
// byte-identical files.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <filesystem>
#include <fstream>
#include <array>
#include <map>

#include "generator/io/export.h"
#include "generator/io/targets.h"

using namespace masonry::gen;
namespace fs = std::filesystem;

namespace {

ShellBlocks small_model() {
  auto S = make_expression_field("1.2 - 0.35*(x^2 + y^2)");
  TessellationOptions o;
  o.count = 60;
  o.thickness = 0.08;
  o.domain_vertices = 3000;
  Domain d{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, {}};
  return tessellate(d, *S, {SupportSpec{SupportSpec::Kind::BoundaryAll, {}}}, o, "export test");
}

const ShellBlocks& model() {
  static const ShellBlocks t = small_model();
  return t;
}

fs::path temp(const std::string& name, const std::string& bytes) {
  const fs::path p = fs::temp_directory_path() / ("masonry-export-" + std::to_string(::getpid()) + "-" + name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

// Static bodies exported beside the blocks (the physics builds abutments; any block will do here).
const std::vector<Block> kSupports = {box_block({-2, -2, -0.2}, {2, -1.9, 0.1}), box_block({-2, 1.9, -0.2}, {2, 2, 0.1})};

}  // namespace

TEST(Export, GlbReloadsWithTheSameNodesExtrasAndGeometry) {
  const ShellBlocks& t = model();
  ExportOptions eo;
  eo.density_kg_m3 = 2200;
  const std::string glb = blocks_glb(t, kSupports, eo);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(glb.data()),
                                          unsigned(glb.size())))
      << err;
  ASSERT_EQ(m.nodes.size(), t.solids.size() + kSupports.size());
  EXPECT_TRUE(m.extensionsRequired.empty());
  EXPECT_EQ(m.extensionsUsed.size(), 2u);
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const auto& n = m.nodes[b];
    char name[16];
    std::snprintf(name, sizeof name, "B%04d", int(b));
    EXPECT_EQ(n.name, name);
    EXPECT_EQ(n.extras.Get("id").GetNumberAsInt(), int(b));
    EXPECT_NEAR(n.extras.Get("mass_kg").GetNumberAsDouble(), 2200 * t.info[b].mass.volume, 1e-9);
    EXPECT_EQ(n.extras.Get("supported").Get<bool>(), t.info[b].supported);
    EXPECT_EQ(size_t(n.extras.Get("neighbours").ArrayLen()), t.info[b].neighbours.size());
    // Geometry: node translation + vertex positions reproduce the solid's vertices.
    const auto& prim = m.meshes[size_t(n.mesh)].primitives[0];
    const auto& acc = m.accessors[size_t(prim.attributes.at("POSITION"))];
    size_t tris = 0;
    for (const auto& f : t.solids[b].faces) tris += f.size() - 2;
    ASSERT_EQ(acc.count, 3 * tris);
    const auto& view = m.bufferViews[size_t(acc.bufferView)];
    const float* p = reinterpret_cast<const float*>(m.buffers[0].data.data() + view.byteOffset + acc.byteOffset);
    double worst = 0;
    for (size_t i = 0; i < acc.count; ++i) {
      const Eigen::Vector3d q(p[3 * i] + n.translation[0], p[3 * i + 1] + n.translation[1], p[3 * i + 2] + n.translation[2]);
      double best = 1e300;
      for (Eigen::Index v = 0; v < t.solids[b].vertices.rows(); ++v)
        best = std::min(best, (q - t.solids[b].vertices.row(v).transpose()).norm());
      worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 1e-6) << b;
    EXPECT_NEAR(n.translation[0], t.info[b].mass.centroid.x(), 1e-12);
  }
}

TEST(Export, StlFilesReloadWatertightInMillimetres) {
  const ShellBlocks& t = model();
  for (size_t b = 0; b < t.solids.size(); b += 7) {
    const fs::path p = temp("b.stl", block_stl(t.solids[b], 0.1, "B"));
    Assimp::Importer imp;
    const aiScene* s = imp.ReadFile(p.string(), 0);
    ASSERT_TRUE(s && s->mNumMeshes == 1) << imp.GetErrorString();
    const aiMesh* mesh = s->mMeshes[0];
    // Weld by exact position (STL is a triangle soup), then every edge must be used twice.
    std::map<std::array<float, 3>, unsigned> weld;
    auto vid = [&](unsigned i) {
      const aiVector3D& v = mesh->mVertices[i];
      return weld.emplace(std::array<float, 3>{v.x, v.y, v.z}, unsigned(weld.size())).first->second;
    };
    std::map<std::pair<unsigned, unsigned>, int> uses;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      ASSERT_EQ(mesh->mFaces[f].mNumIndices, 3u);
      for (unsigned k = 0; k < 3; ++k) {
        const unsigned a = vid(mesh->mFaces[f].mIndices[k]), c = vid(mesh->mFaces[f].mIndices[(k + 1) % 3]);
        uses[{std::min(a, c), std::max(a, c)}]++;
      }
    }
    for (const auto& [e, n] : uses) EXPECT_EQ(n, 2) << "block " << b << " edge used " << n << " times";
    EXPECT_EQ(weld.size(), size_t(t.solids[b].vertices.rows())) << b;
    // 1:10 print scale in millimetres: x extent = 100 × the model's extent in metres.
    double lo = 1e300, hi = -1e300;
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) lo = std::min(lo, double(mesh->mVertices[v].x)), hi = std::max(hi, double(mesh->mVertices[v].x));
    const double ext = t.solids[b].vertices.col(0).maxCoeff() - t.solids[b].vertices.col(0).minCoeff();
    EXPECT_NEAR(hi - lo, 100.0 * ext, 1e-3 * 100 * ext);
    fs::remove(p);
  }
}

TEST(Export, ThreeMfKitLoadsInAssimpWithEveryPart) {
  const ShellBlocks& t = model();
  const fs::path p = temp("kit.3mf", kit_3mf(t, ExportOptions{}));
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(p.string(), 0);
  ASSERT_TRUE(s) << imp.GetErrorString();
  EXPECT_EQ(s->mNumMeshes, unsigned(t.solids.size()));
  size_t verts = 0, expect = 0;
  for (unsigned i = 0; i < s->mNumMeshes; ++i) verts += s->mMeshes[i]->mNumVertices;
  for (const auto& b : t.solids) expect += size_t(b.vertices.rows());
  EXPECT_GE(verts, expect);
  fs::remove(p);
}

TEST(Export, OutputsAreByteIdenticalAcrossRuns) {
  const ShellBlocks a = small_model(), b = small_model();
  const ExportOptions eo;
  EXPECT_EQ(blocks_glb(a, kSupports, eo), blocks_glb(b, kSupports, eo));
  EXPECT_EQ(kit_3mf(a, eo), kit_3mf(b, eo));
  EXPECT_EQ(parts_manifest_json(a, eo), parts_manifest_json(b, eo));
  EXPECT_EQ(parts_manifest_csv(a, eo), parts_manifest_csv(b, eo));
  EXPECT_EQ(blocks_obj(a, kSupports), blocks_obj(b, kSupports));
  EXPECT_EQ(block_stl(a.solids[3], 1.0, "B0003"), block_stl(b.solids[3], 1.0, "B0003"));
  EXPECT_EQ(blocks_render_png(a, kSupports, 320, 240), blocks_render_png(b, kSupports, 320, 240));
  Domain d{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, {}};
  EXPECT_EQ(blocks_plan_svg(d, a), blocks_plan_svg(d, b));
}
