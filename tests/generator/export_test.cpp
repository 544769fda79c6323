// Exports opened by their consumers: GLB by tinygltf (+Y up, physics), STL and 3MF by assimp and
// read back byte by byte (parts on the bed, packed plates, the transform back to the assembly);
// same input gives byte-identical files.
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
#include <cstring>
#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include "generator/io/export.h"
#include "generator/io/print_kit.h"
#include "generator/core/errors.h"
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

// glTF's frame (+Y up): the toolkit's (x, y, z) is (x, -z, y)... i.e. glTF (X, Y, Z) = (x, z, -y).
Eigen::Vector3d yup(const Eigen::Vector3d& p) { return {p.x(), p.z(), -p.y()}; }

struct Stl {
  std::vector<Eigen::Vector3d> tri;  // 3 per triangle
};
Stl read_stl(const std::string& bytes) {
  Stl s;
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  EXPECT_EQ(bytes.size(), 84 + 50 * size_t(n));
  for (std::uint32_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      float v[3];
      std::memcpy(v, bytes.data() + 84 + 50 * i + 12 + 12 * k, 12);
      s.tri.emplace_back(v[0], v[1], v[2]);
    }
  return s;
}

TEST(Export, GlbReloadsYUpWithTheSameNodesExtrasAndGeometry) {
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
  EXPECT_EQ(m.extensionsUsed.size(), 3u);
  double ymin = 1e300, ymax = -1e300;
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const auto& n = m.nodes[b];
    char name[16];
    std::snprintf(name, sizeof name, "B%04d", int(b));
    EXPECT_EQ(n.name, name);
    EXPECT_EQ(n.extras.Get("id").GetNumberAsInt(), int(b));
    EXPECT_NEAR(n.extras.Get("mass_kg").GetNumberAsDouble(), 2200 * t.info[b].mass.volume, 1e-9);
    EXPECT_EQ(n.extras.Get("supported").Get<bool>(), t.info[b].supported);
    EXPECT_EQ(size_t(n.extras.Get("neighbours").ArrayLen()), t.info[b].neighbours.size());
    // Geometry: node translation + vertex positions reproduce the solid's vertices, +Y up.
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
      ymin = std::min(ymin, q.y()), ymax = std::max(ymax, q.y());
      double best = 1e300;
      for (Eigen::Index v = 0; v < t.solids[b].vertices.rows(); ++v)
        best = std::min(best, (q - yup(t.solids[b].vertices.row(v).transpose())).norm());
      worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 1e-6) << b;
    EXPECT_NEAR(n.translation[1], t.info[b].mass.centroid.z(), 1e-12);
    EXPECT_NEAR(n.translation[2], -t.info[b].mass.centroid.y(), 1e-12);
    // physics: a dynamic body with its mass in both drafts, a convex collider
    const auto& khr = n.extensions.at("KHR_physics_rigid_bodies");
    EXPECT_NEAR(khr.Get("motion").Get("mass").GetNumberAsDouble(), 2200 * t.info[b].mass.volume, 1e-9);
    EXPECT_TRUE(khr.Get("collider").Get("geometry").Get("convexHull").Get<bool>());
    EXPECT_EQ(khr.Get("collider").Get("geometry").Get("node").GetNumberAsInt(), int(b));  // its own mesh
    EXPECT_EQ(n.extensions.at("OMI_physics_body").Get("motion").Get("type").Get<std::string>(), "dynamic");
  }
  // the dome (1.2 m high, 2 m wide in plan) stands along +Y
  double zmin = 1e300, zmax = -1e300;
  for (const auto& s : t.solids) zmin = std::min(zmin, s.vertices.col(2).minCoeff()), zmax = std::max(zmax, s.vertices.col(2).maxCoeff());
  EXPECT_NEAR(ymax - ymin, zmax - zmin, 1e-6);
  // supports: static colliders (no KHR motion), so blocks cannot fall through them
  for (size_t s = 0; s < kSupports.size(); ++s) {
    const auto& n = m.nodes[t.solids.size() + s];
    EXPECT_EQ(n.extensions.at("OMI_physics_body").Get("motion").Get("type").Get<std::string>(), "static");
    EXPECT_FALSE(n.extensions.at("KHR_physics_rigid_bodies").Has("motion"));
    EXPECT_TRUE(n.extensions.at("KHR_physics_rigid_bodies").Has("collider"));
  }
  const auto& mat = m.extensions.at("KHR_physics_rigid_bodies").Get("physicsMaterials").Get(0);
  EXPECT_DOUBLE_EQ(mat.Get("staticFriction").GetNumberAsDouble(), eo.friction);
}

TEST(Export, GlbCarriesTheSimulationsPiecesAndFixedBlocks) {
  const ShellBlocks& t = model();
  ExportOptions eo;
  eo.fixed.assign(t.solids.size(), false);
  eo.fixed[0] = true;
  eo.collision_pieces.resize(t.solids.size());
  eo.collision_pieces[1] = {box_block({0, 0, 0}, {0.1, 0.1, 0.1}), box_block({0.1, 0, 0}, {0.2, 0.1, 0.1})};
  const std::string glb = blocks_glb(t, kSupports, eo);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(glb.data()), unsigned(glb.size())));
  ASSERT_EQ(m.nodes.size(), t.solids.size() + kSupports.size() + 4);  // 2 pieces + 2 geometry nodes
  EXPECT_EQ(m.scenes[0].nodes.size(), t.solids.size() + kSupports.size());  // geometry nodes outside the scene
  EXPECT_EQ(m.nodes[0].extensions.at("OMI_physics_body").Get("motion").Get("type").Get<std::string>(), "static");
  EXPECT_FALSE(m.nodes[0].extensions.at("KHR_physics_rigid_bodies").Has("motion"));
  const auto& n1 = m.nodes[1];
  EXPECT_FALSE(n1.extensions.at("KHR_physics_rigid_bodies").Has("collider"));  // on the pieces
  ASSERT_EQ(n1.children.size(), 2u);
  for (int c : n1.children) {
    const auto& piece = m.nodes[size_t(c)];
    EXPECT_EQ(piece.mesh, -1);  // not drawn
    const int geo = piece.extensions.at("KHR_physics_rigid_bodies").Get("collider").Get("geometry").Get("node").GetNumberAsInt();
    const int mesh = m.nodes[size_t(geo)].mesh;
    const int omi_shape = piece.extensions.at("OMI_physics_body").Get("collider").Get("shape").GetNumberAsInt();
    EXPECT_EQ(m.extensions.at("OMI_physics_shape").Get("shapes").Get(omi_shape).Get("convex").Get("mesh").GetNumberAsInt(), mesh);
    EXPECT_EQ(m.accessors[size_t(m.meshes[size_t(mesh)].primitives[0].attributes.at("POSITION"))].count, 36u);  // a box
  }
}

TEST(Export, PrintKitPartsLieFlatOnTheBedAndMapBackToTheAssembly) {
  const ShellBlocks& t = model();
  const double scale = 0.1;
  const PrintKit kit = plan_print_kit(t, scale);
  ASSERT_EQ(kit.parts.size(), t.solids.size());
  std::vector<double> fractions;
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const Stl s = read_stl(print_stl(t, kit, int(b)));
    // on the bed: lowest point at z = 0
    double zmin = 1e300, vol = 0, contact = 0;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (const auto& p : s.tri) zmin = std::min(zmin, p.z()), lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    EXPECT_NEAR(zmin, 0.0, 1e-4) << b;
    for (size_t i = 0; i < s.tri.size(); i += 3) {
      const Eigen::Vector3d &a = s.tri[i], &c = s.tri[i + 1], &d = s.tri[i + 2];
      vol += a.dot(c.cross(d)) / 6;
      const Eigen::Vector3d n = (c - a).cross(d - a);
      if (a.z() < 0.1 && c.z() < 0.1 && d.z() < 0.1 && n.z() < 0) contact += -0.5 * n.z();  // facing the bed
    }
    // volume preserved at print scale (mm^3), the part centred, the contact what the manifest says
    EXPECT_NEAR(vol, t.info[b].mass.volume * std::pow(1000 * scale, 3), 1e-4 * vol) << b;
    EXPECT_NEAR(lo.x() + hi.x(), 0.0, 1e-3);
    EXPECT_NEAR(lo.y() + hi.y(), 0.0, 1e-3);
    EXPECT_NEAR(contact, kit.parts[b].contact_mm2, 1e-3 * contact + 1e-6) << b;
    fractions.push_back(contact / kit.parts[b].footprint_mm2);
    // the transform back reproduces the assembled vertices
    const Eigen::Matrix4d M = kit.parts[b].to_assembled();
    double worst = 0;
    for (const auto& p : s.tri) {
      const Eigen::Vector3d x = (M * p.homogeneous()).head<3>();
      double best = 1e300;
      for (Eigen::Index v = 0; v < t.solids[b].vertices.rows(); ++v) best = std::min(best, (x - t.solids[b].vertices.row(v).transpose()).norm());
      worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 1e-6) << b;
  }
  std::sort(fractions.begin(), fractions.end());
  EXPECT_GE(fractions.front(), 0.3) << "every part's first layer >= 30 % of its footprint";
}

TEST(Export, PrintKitPacksPlatesInsideTheBedWithoutOverlap) {
  const ShellBlocks& t = model();
  for (const Eigen::Vector2d& bed : {Eigen::Vector2d(250, 210), Eigen::Vector2d(80, 60)}) {
    PrintKitOptions o;
    o.bed_mm = bed;
    const PrintKit kit = plan_print_kit(t, 0.1, o);
    std::map<int, std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>> rects;
    for (size_t b = 0; b < t.solids.size(); ++b) {
      const PrintPart& p = kit.parts[b];
      ASSERT_TRUE(p.fits_bed);
      ASSERT_GE(p.plate, 1);
      ASSERT_LE(p.plate, kit.plates);
      const Stl s = read_stl(print_stl(t, kit, int(b)));  // extent measured on the file
      Eigen::Vector2d lo(1e300, 1e300), hi = -lo;
      for (const auto& q : s.tri) lo = lo.cwiseMin(q.head<2>() + p.plate_position_mm), hi = hi.cwiseMax(q.head<2>() + p.plate_position_mm);
      EXPECT_GE(lo.minCoeff(), o.margin_mm - 1e-6);
      EXPECT_LE(hi.x(), bed.x() - o.margin_mm + 1e-6);
      EXPECT_LE(hi.y(), bed.y() - o.margin_mm + 1e-6);
      for (const auto& [a, c] : rects[p.plate]) {
        const bool apart = hi.x() <= a.x() + 1e-6 || c.x() <= lo.x() + 1e-6 || hi.y() <= a.y() + 1e-6 || c.y() <= lo.y() + 1e-6;
        EXPECT_TRUE(apart) << "block " << b << " overlaps another on plate " << p.plate;
      }
      rects[p.plate].emplace_back(lo, hi);
    }
    EXPECT_EQ(int(rects.size()), kit.plates);
    // every plate loads in assimp with its parts
    for (int pl = 1; pl <= kit.plates; ++pl) {
      const fs::path f = temp("plate.3mf", plate_3mf(t, kit, pl));
      Assimp::Importer imp;
      const aiScene* sc = imp.ReadFile(f.string(), 0);
      ASSERT_TRUE(sc) << imp.GetErrorString();
      EXPECT_EQ(sc->mNumMeshes, unsigned(rects[pl].size()));
      fs::remove(f);
    }
  }
  PrintKitOptions tiny;
  tiny.bed_mm = {40, 40};  // smaller than the parts at 1:10: each alone, flagged
  const PrintKit k = plan_print_kit(t, 0.1, tiny);
  int misfits = 0;
  for (const auto& p : k.parts) misfits += !p.fits_bed;
  EXPECT_GT(misfits, 0);
  tiny.bed_mm = {18, 300};  // no room inside the margins
  EXPECT_THROW(plan_print_kit(t, 0.1, tiny), masonry::InvalidInput);
  EXPECT_THROW(parse_bed("250", "--bed"), masonry::InvalidInput);
  EXPECT_THROW(parse_bed("250x-3", "--bed"), masonry::InvalidInput);
  EXPECT_THROW(parse_bed("250x210x3", "--bed"), masonry::InvalidInput);
  EXPECT_EQ(parse_bed("300X200", "--bed"), Eigen::Vector2d(300, 200));
}

TEST(Export, GlbAndObjLoadInAssimpUprightWithEveryBlock) {
  // assimp's glTF 2.0 and OBJ importers (what Godot 3 and many engines use): one mesh per block
  // (supports too), named by the block, and the dome's height along +Y
  const ShellBlocks& t = model();
  double zlo = 1e300, zhi = -1e300;
  for (const auto& b : t.solids) zlo = std::min(zlo, b.vertices.col(2).minCoeff()), zhi = std::max(zhi, b.vertices.col(2).maxCoeff());
  for (const char* ext : {"glb", "obj"}) {
    const std::string bytes = std::string(ext) == "glb" ? blocks_glb(t, kSupports, ExportOptions{}) : blocks_obj(t, kSupports);
    const fs::path p = temp(std::string("blocks.") + ext, bytes);
    Assimp::Importer imp;
    const aiScene* s = imp.ReadFile(p.string(), 0);
    ASSERT_TRUE(s) << ext << ": " << imp.GetErrorString();
    EXPECT_EQ(s->mNumMeshes, unsigned(t.solids.size() + kSupports.size())) << ext;
    double ylo = 1e300, yhi = -1e300;
    std::set<std::string> names;
    // walk the node tree with its transforms (world positions as the importer's user sees them)
    std::function<void(const aiNode*, aiMatrix4x4)> walk = [&](const aiNode* n, aiMatrix4x4 m) {
      m = m * n->mTransformation;
      for (unsigned k = 0; k < n->mNumMeshes; ++k) {
        const aiMesh* mesh = s->mMeshes[n->mMeshes[k]];
        const std::string name = n->mName.C_Str();
        names.insert(name);
        if (name.rfind("support", 0) == 0) continue;  // blocks only (supports reach below)
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
          const aiVector3D w = m * mesh->mVertices[v];
          ylo = std::min(ylo, double(w.y)), yhi = std::max(yhi, double(w.y));
        }
      }
      for (unsigned c = 0; c < n->mNumChildren; ++c) walk(n->mChildren[c], m);
    };
    walk(s->mRootNode, aiMatrix4x4());
    EXPECT_NEAR(yhi - ylo, zhi - zlo, 1e-5) << ext;
    EXPECT_NEAR(yhi, zhi, 1e-5) << ext;
    EXPECT_TRUE(names.count("B0000")) << ext;
    fs::remove(p);
  }
}

TEST(Export, StlFilesReloadWatertight) {
  const ShellBlocks& t = model();
  const PrintKit kit = plan_print_kit(t, 0.1);
  for (size_t b = 0; b < t.solids.size(); b += 7) {
    const fs::path p = temp("b.stl", print_stl(t, kit, int(b)));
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
    fs::remove(p);
  }
}

TEST(Export, OutputsAreByteIdenticalAcrossRuns) {
  const ShellBlocks a = small_model(), b = small_model();
  const ExportOptions eo;
  const PrintKit ka = plan_print_kit(a, 0.1), kb = plan_print_kit(b, 0.1);
  EXPECT_EQ(blocks_glb(a, kSupports, eo), blocks_glb(b, kSupports, eo));
  EXPECT_EQ(plate_3mf(a, ka, 1), plate_3mf(b, kb, 1));
  EXPECT_EQ(plate_svg(ka, 1), plate_svg(kb, 1));
  EXPECT_EQ(print_manifest_json(a, ka, eo), print_manifest_json(b, kb, eo));
  EXPECT_EQ(print_manifest_csv(a, ka, eo), print_manifest_csv(b, kb, eo));
  EXPECT_EQ(blocks_obj(a, kSupports), blocks_obj(b, kSupports));
  EXPECT_EQ(print_stl(a, ka, 3), print_stl(b, kb, 3));
  EXPECT_EQ(blocks_render_png(a, kSupports, 320, 240), blocks_render_png(b, kSupports, 320, 240));
  Domain d{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, {}};
  EXPECT_EQ(blocks_plan_svg(d, a), blocks_plan_svg(d, b));
}
