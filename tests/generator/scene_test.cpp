// generator/io/scene.h: parse_scene, load_scene and apply_overrides against the contract of the
// header and scenes/README.md. Oracles: the values written in each JSON text (every section must
// arrive in the typed model unchanged), hand-computed derived values (ρ = density · g · thickness,
// resolved paths, the heights of a known mesh and a uniform heightmap), and the documented
// message format "<file>: <JSON path>: <problem>" of InvalidInput.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "generator/core/errors.h"
#include "generator/core/raster.h"
#include "generator/io/scene.h"
#include "test_util.h"

using namespace masonry;
using namespace masonry::gen;
namespace fs = std::filesystem;

namespace {

// A path that is never read: only names the scene in messages and anchors relative paths.
const std::string kFile = "/virtual/scenes/my_scene.json";

// The smallest valid scene (function target, square domain).
const char* kMinimal = R"j({
  "target": {"function": "1 - 0.25*(x^2 + y^2)"},
  "domain": {"outer": [[-1, -1], [1, -1], [1, 1], [-1, 1]]}
})j";

nlohmann::json minimal() { return nlohmann::json::parse(kMinimal); }

Scene parse(const nlohmann::json& j, const std::string& file = kFile) { return parse_scene(j.dump(), file); }

// The InvalidInput message of parsing `j`, or "" when it does not throw InvalidInput.
std::string error_of(const nlohmann::json& j, const std::string& file = kFile) {
  try {
    parse_scene(j.dump(), file);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

bool has_warning(const Scene& s, const std::string& needle) {
  for (const auto& w : s.warnings)
    if (w.find(needle) != std::string::npos) return true;
  return false;
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("masonry-scene-test-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

// ---- every section into the typed model ----------------------------------------------------

TEST(Scene, EverySectionArrivesInTheTypedModel) {
  const auto j = nlohmann::json::parse(R"j({
    "name": "full",
    "description": "all sections",
    "target": {"function": "0.5 - 0.3*(x^2 + y^2)"},
    "domain": {"outer": [[-1, -1], [1, -1], [1, 1], [-1, 1]],
               "holes": [[[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]]},
    "supports": [{"boundary": "outer"}, {"boundary": "all"},
                 {"polyline": [[-1, -1], [1, -1]]}, {"point": [0.5, 0.5]}],
    "material": {"density": 2400, "thickness": 0.1, "gravity": 9.0},
    "loads": "projected",
    "form_diagram": {"grid": {"nx": 12, "ny": 7, "snap_tolerance": 0.01}},
    "blocks": {"count": 99, "size": 0.2, "print_scale": 0.01, "domain_vertices": 5000},
    "fit": {"max_angle_deg": 0.5, "beta": 0.25, "reciprocal_method": "paper",
            "reciprocal_max_iterations": 777, "anderson_depth": 3, "max_iterations": 42,
            "relative_tolerance": 1e-7, "patience": 9, "move_form": false,
            "min_force_density_rel": 1e-3, "hausdorff_refine": 5, "descent": "lbfgs",
            "lbfgs_memory": 4, "rms_height_tolerance": 2e-4},
    "simulation": {"preset": "screening"},
    "assembly": {"kind": "arch"}
  })j");
  const Scene s = parse(j);
  EXPECT_EQ(s.name, "full");
  EXPECT_EQ(s.path, kFile);
  EXPECT_EQ(s.target_kind, TargetKind::Function);
  EXPECT_EQ(s.target_source, "0.5 - 0.3*(x^2 + y^2)");
  ASSERT_TRUE(s.target);
  EXPECT_NEAR(s.target->height(0.0, 0.0), 0.5, 1e-15);
  EXPECT_NEAR(s.target->height(1.0, -1.0), 0.5 - 0.6, 1e-15);

  ASSERT_EQ(s.domain.outer.size(), 4u);
  ASSERT_EQ(s.domain.holes.size(), 1u);
  EXPECT_NEAR(domain_area(s.domain), 4.0 - 0.16, 1e-12);

  ASSERT_EQ(s.supports.size(), 4u);
  EXPECT_EQ(s.supports[0].kind, SupportSpec::Kind::BoundaryOuter);
  EXPECT_TRUE(s.supports[0].points.empty());
  EXPECT_EQ(s.supports[1].kind, SupportSpec::Kind::BoundaryAll);
  EXPECT_EQ(s.supports[2].kind, SupportSpec::Kind::Polyline);
  ASSERT_EQ(s.supports[2].points.size(), 2u);
  EXPECT_EQ(s.supports[2].points[0], Eigen::Vector2d(-1, -1));
  EXPECT_EQ(s.supports[2].points[1], Eigen::Vector2d(1, -1));
  EXPECT_EQ(s.supports[3].kind, SupportSpec::Kind::Point);
  ASSERT_EQ(s.supports[3].points.size(), 1u);
  EXPECT_EQ(s.supports[3].points[0], Eigen::Vector2d(0.5, 0.5));

  EXPECT_EQ(s.material.density_kg_m3, 2400.0);
  EXPECT_EQ(s.material.thickness_m, 0.1);
  EXPECT_EQ(s.material.gravity_m_s2, 9.0);
  EXPECT_NEAR(s.material.rho(), 2400.0 * 9.0 * 0.1, 1e-9);  // 2160 N/m²
  EXPECT_EQ(s.loads, LoadModel::Projected);

  ASSERT_TRUE(std::holds_alternative<GridSpec>(s.form));
  const auto& g = std::get<GridSpec>(s.form);
  EXPECT_EQ(g.nx, 12);
  EXPECT_EQ(g.ny, 7);
  EXPECT_EQ(g.snap_tolerance, 0.01);
  EXPECT_FALSE(s.generates_form());
  EXPECT_EQ(s.generate(), nullptr);

  EXPECT_EQ(s.blocks.count, 99);
  EXPECT_EQ(s.blocks.size, 0.2);
  EXPECT_EQ(s.blocks.domain_vertices, 5000);
  EXPECT_EQ(s.blocks.thickness, 0.1);  // default: material.thickness
  EXPECT_EQ(s.print_scale, 0.01);

  EXPECT_EQ(s.fit.reciprocal.max_angle_deg, 0.5);
  EXPECT_EQ(s.fit.reciprocal.beta, 0.25);
  EXPECT_EQ(s.fit.reciprocal.method, ReciprocalOptions::Method::Paper);
  EXPECT_EQ(s.fit.reciprocal.max_iterations, 777);
  EXPECT_EQ(s.fit.reciprocal.anderson_depth, 3);
  EXPECT_EQ(s.fit.max_iterations, 42);
  EXPECT_EQ(s.fit.relative_tolerance, 1e-7);
  EXPECT_EQ(s.fit.patience, 9);
  EXPECT_FALSE(s.fit.move_form);
  EXPECT_EQ(s.fit.min_force_density_rel, 1e-3);
  EXPECT_EQ(s.fit.descent, BestFitOptions::Descent::Lbfgs);
  EXPECT_EQ(s.fit.lbfgs_memory, 4);
  EXPECT_EQ(s.fit.rms_height_tolerance_rel, 2e-4);
  // the fit's loads come from the material section
  EXPECT_EQ(s.fit.loads, LoadModel::Projected);
  EXPECT_NEAR(s.fit.rho_N_per_m2, 2160.0, 1e-9);
  ASSERT_TRUE(s.hausdorff_refine.has_value());
  EXPECT_EQ(*s.hausdorff_refine, 5);
  // description, simulation and assembly are known keys: no warning
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
}

TEST(Scene, DefaultsOfAMinimalScene) {
  const Scene s = parse(minimal());
  EXPECT_EQ(s.name, "my_scene");  // the file's stem
  ASSERT_EQ(s.supports.size(), 1u);
  EXPECT_EQ(s.supports[0].kind, SupportSpec::Kind::BoundaryOuter);
  EXPECT_EQ(s.loads, LoadModel::Surface);
  EXPECT_EQ(s.fit.loads, LoadModel::Surface);
  ASSERT_TRUE(std::holds_alternative<GridSpec>(s.form));
  EXPECT_EQ(std::get<GridSpec>(s.form).nx, 20);
  EXPECT_EQ(std::get<GridSpec>(s.form).ny, 20);
  EXPECT_EQ(std::get<GridSpec>(s.form).snap_tolerance, 0.0);
  EXPECT_EQ(s.material.density_kg_m3, 2000.0);
  EXPECT_EQ(s.material.thickness_m, 0.05);
  EXPECT_EQ(s.material.gravity_m_s2, 9.81);
  EXPECT_NEAR(s.fit.rho_N_per_m2, 2000.0 * 9.81 * 0.05, 1e-12);  // 981 N/m²
  EXPECT_EQ(s.blocks.thickness, 0.05);
  EXPECT_EQ(s.print_scale, 1.0);
  EXPECT_FALSE(s.hausdorff_refine.has_value());
  EXPECT_TRUE(s.warnings.empty());
}

TEST(Scene, BlocksThicknessDefaultsToMaterialThickness) {
  auto j = minimal();
  j["material"] = {{"thickness", 0.12}};
  const Scene s = parse(j);
  EXPECT_EQ(s.blocks.thickness, 0.12);
  EXPECT_TRUE(s.warnings.empty());
  // given and equal: no warning either
  j["blocks"] = {{"thickness", 0.12}};
  const Scene e = parse(j);
  EXPECT_EQ(e.blocks.thickness, 0.12);
  EXPECT_TRUE(e.warnings.empty());
}

TEST(Scene, BlocksThicknessDifferentFromMaterialIsAWarning) {
  auto j = minimal();
  j["material"] = {{"thickness", 0.05}};
  j["blocks"] = {{"thickness", 0.08}};
  const Scene s = parse(j);
  EXPECT_EQ(s.blocks.thickness, 0.08);
  EXPECT_EQ(s.material.thickness_m, 0.05);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("/blocks/thickness"), std::string::npos) << s.warnings[0];
  EXPECT_NE(s.warnings[0].find("/material/thickness"), std::string::npos) << s.warnings[0];
  // the fit's self-weight keeps the material's thickness
  EXPECT_NEAR(s.fit.rho_N_per_m2, 2000.0 * 9.81 * 0.05, 1e-12);
}

TEST(Scene, FormFileIsResolvedAgainstTheSceneFolder) {
  auto j = nlohmann::json::parse(R"j({"target": {"function": "x + y"}, "form_diagram": {"file": "forms/gamma.json"}})j");
  const Scene s = parse(j);  // a function target with a file form needs no domain
  ASSERT_TRUE(std::holds_alternative<FormFileSpec>(s.form));
  EXPECT_EQ(std::get<FormFileSpec>(s.form).path, "/virtual/scenes/forms/gamma.json");
  EXPECT_TRUE(s.domain.outer.empty());
  j["form_diagram"]["file"] = "../shared/../gamma.json";
  EXPECT_EQ(std::get<FormFileSpec>(parse(j).form).path, "/virtual/gamma.json");
  j["form_diagram"]["file"] = "/abs/gamma.json";
  EXPECT_EQ(std::get<FormFileSpec>(parse(j).form).path, "/abs/gamma.json");
}

TEST(Scene, FormGenerateOptionsAndBlockHeuristics) {
  auto j = minimal();
  j["form_diagram"] = nlohmann::json::parse(R"j({"generate": {
      "vertices": 321, "tolerance": 0.07, "domain_vertices": 4321,
      "heuristics": {"open_edges": false, "creases": true, "anticlastic": false},
      "crease_angle_deg": 25, "alpha": 0.3, "omega": 0.2, "anticlastic_threshold": 0.05,
      "mbo_iterations": 11, "miq_refine": false}})j");
  const Scene s = parse(j);
  ASSERT_TRUE(s.generates_form());
  const FormGenerateOptions* g = s.generate();
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->target_vertices, 321);
  EXPECT_EQ(g->remesh.tolerance, 0.07);
  EXPECT_EQ(g->domain_vertices, 4321);
  EXPECT_FALSE(g->flow.open_edges);
  EXPECT_TRUE(g->flow.creases);
  EXPECT_FALSE(g->flow.anticlastic);
  EXPECT_EQ(g->flow.crease_angle_deg, 25.0);
  EXPECT_EQ(g->flow.alpha, 0.3);
  EXPECT_EQ(g->flow.omega, 0.2);
  EXPECT_EQ(g->flow.anticlastic_threshold, 0.05);
  EXPECT_EQ(g->field.mbo_iterations, 11);
  EXPECT_FALSE(g->field.miq_refine);
  // §6: the blocks use the heuristics of the form diagram
  EXPECT_FALSE(s.blocks.heuristics.open_edges);
  EXPECT_TRUE(s.blocks.heuristics.creases);
  EXPECT_FALSE(s.blocks.heuristics.anticlastic);
  EXPECT_EQ(s.blocks.heuristics.crease_angle_deg, 25.0);
  EXPECT_EQ(s.blocks.heuristics.alpha, 0.3);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(Scene, MeshTargetImpliesItsDomain) {
  // bump.obj: z = 0.4 - 0.3 (x² + y²) sampled on a 13 x 13 grid over [-1, 1]²
  const Scene s = load_scene(masonry::test::data_path("scenes/bumps_mesh.json"));
  EXPECT_EQ(s.name, "mesh-target");
  EXPECT_EQ(s.target_kind, TargetKind::Mesh);
  EXPECT_EQ(s.target_source, fs::path(masonry::test::data_path("scenes/bump.obj")).lexically_normal().string());
  ASSERT_TRUE(s.target);
  EXPECT_NEAR(s.target->height(0.0, 0.0), 0.4, 1e-6);
  EXPECT_NEAR(s.target->height(-1.0, -1.0), -0.2, 1e-6);
  EXPECT_NEAR(domain_area(s.domain), 4.0, 1e-6);
  EXPECT_NEAR(domain_perimeter(s.domain), 8.0, 1e-6);
  EXPECT_EQ(s.fit.max_iterations, 20);
  EXPECT_EQ(std::get<GridSpec>(s.form).nx, 8);
}

TEST(Scene, HeightmapTargetIsScaledAndImpliesARectangle) {
  const fs::path dir = temp_dir();
  {
    raster::Image img(8, 4, 255);  // all white: the top of the height range
    std::ofstream(dir / "white.png", std::ios::binary) << raster::encode_png(img);
  }
  const std::string file = (dir / "hm.json").string();
  const auto j = nlohmann::json::parse(R"j({"target": {"heightmap": "white.png", "size": [3, 2], "height": 0.7}})j");
  const Scene s = parse(j, file);
  EXPECT_EQ(s.target_kind, TargetKind::Heightmap);
  EXPECT_EQ(s.target_source, (dir / "white.png").string());
  ASSERT_TRUE(s.target);
  EXPECT_NEAR(s.target->height(1.5, 1.0), 0.7, 1e-12);
  EXPECT_NEAR(s.target->height(0.1, 1.9), 0.7, 1e-12);
  EXPECT_NEAR(domain_area(s.domain), 6.0, 1e-12);
  EXPECT_NEAR(domain_perimeter(s.domain), 10.0, 1e-12);
  // a missing image is an I/O error naming the scene and the path
  const auto missing = nlohmann::json::parse(R"j({"target": {"heightmap": "none.png", "size": [3, 2]}})j");
  try {
    parse(missing, file);
    ADD_FAILURE() << "no IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/target/heightmap"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// decode_grey_image on the channel layouts a user's image arrives in. Oracle: grey by stb's luma
// weights (77 R + 150 G + 29 B) / 256 of hand-written pixels, 8-bit values scaled by 257 to 16 bits.
// The 16-bit colour PPM is the fuzz_heightmap find: stb 2.27 converted it to one channel with its
// 8-bit routine and returned half the buffer it claimed (heap overflow under ASan); it also read
// 16-bit PNM samples in host byte order and ignored maxval (the PGM rows fail with stb's reader).
TEST(Scene, HeightmapsInColourAndSixteenBitsDecodeToTheirLuma) {
  // 16-bit PPM (P6, maxval 65535, big-endian samples): 2 x 2 pixels red, green, blue, white
  std::string ppm = "P6\n2 2\n65535\n";
  const int rgb[4][3] = {{65535, 0, 0}, {0, 65535, 0}, {0, 0, 65535}, {65535, 65535, 65535}};
  for (const auto& px : rgb)
    for (int c = 0; c < 3; ++c) {
      ppm += char(px[c] >> 8);
      ppm += char(px[c] & 255);
    }
  const raster::GreyImage g = raster::decode_grey_image(ppm, 1e6);
  ASSERT_EQ(g.width, 2);
  ASSERT_EQ(g.height, 2);
  ASSERT_EQ(g.pixels.size(), 4u);
  EXPECT_NEAR(g.pixels[0], 77.0 / 256, 1e-9);
  EXPECT_NEAR(g.pixels[1], 150.0 / 256, 1e-9);
  EXPECT_NEAR(g.pixels[2], 29.0 / 256, 1e-9);
  EXPECT_NEAR(g.pixels[3], 1.0, 1e-9);
  // 16-bit grey PGM: the samples themselves
  std::string pgm = "P5\n2 2\n65535\n";
  for (int v : {0, 1000, 40000, 65535}) {
    pgm += char(v >> 8);
    pgm += char(v & 255);
  }
  const raster::GreyImage p = raster::decode_grey_image(pgm, 1e6);
  ASSERT_EQ(p.pixels.size(), 4u);
  EXPECT_NEAR(p.pixels[1], 1000.0 / 65535, 1e-12);
  EXPECT_NEAR(p.pixels[2], 40000.0 / 65535, 1e-12);
  // 8-bit PGM with maxval 100: samples scaled by maxval, not by 255
  const raster::GreyImage m = raster::decode_grey_image(std::string("P5 # a comment\n2 2 100\n") + char(0) + char(25) + char(50) + char(100), 1e6);
  ASSERT_EQ(m.pixels.size(), 4u);
  EXPECT_NEAR(m.pixels[1], 0.25, 1e-12);
  EXPECT_NEAR(m.pixels[3], 1.0, 1e-12);
  // a raster shorter than its header says is refused, not read past
  try {
    (void)raster::decode_grey_image(std::string("P6\n2 2\n65535\n") + std::string(20, 'x'), 1e6);
    ADD_FAILURE() << "short raster accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("shorter"), std::string::npos) << e.what();
  }
  // 8-bit RGB PNG (our own encoder writes three channels): a pixel (200, 100, 50)
  raster::Image img(3, 2, 0);
  img.rgb[0] = 200, img.rgb[1] = 100, img.rgb[2] = 50;
  const raster::GreyImage q = raster::decode_grey_image(raster::encode_png(img), 1e6);
  ASSERT_EQ(q.pixels.size(), 6u);
  EXPECT_NEAR(q.pixels[0], (77.0 * 200 + 150.0 * 100 + 29.0 * 50) / 256 / 255, 1e-9);
  EXPECT_EQ(q.pixels[1], 0.0);
}

TEST(Scene, HausdorffRefineIsOptionalAndRanged) {
  auto j = minimal();
  EXPECT_FALSE(parse(j).hausdorff_refine.has_value());
  j["fit"] = {{"hausdorff_refine", 1}};
  EXPECT_EQ(parse(j).hausdorff_refine.value_or(-1), 1);
  j["fit"] = {{"hausdorff_refine", 64}};
  EXPECT_EQ(parse(j).hausdorff_refine.value_or(-1), 64);
  j["fit"] = {{"hausdorff_refine", 0}};
  EXPECT_NE(error_of(j).find("/fit/hausdorff_refine"), std::string::npos);
  j["fit"] = {{"hausdorff_refine", 2.5}};
  EXPECT_NE(error_of(j).find("/fit/hausdorff_refine"), std::string::npos);
}

// ---- errors name the file and the JSON path --------------------------------------------------

struct BadCase {
  const char* what;
  const char* patch;  // JSON merge patch on the minimal scene
  const char* path;   // JSON path the message must name
};

class SceneError : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneError, InvalidInputNamesFileAndPath) {
  const BadCase& c = GetParam();
  auto j = minimal();
  j.merge_patch(nlohmann::json::parse(c.patch));
  const std::string msg = error_of(j);
  ASSERT_FALSE(msg.empty()) << c.what << ": no InvalidInput";
  // "<file>: <json path>: <problem>"
  EXPECT_EQ(msg.rfind(kFile + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find(std::string(": ") + c.path + ": "), std::string::npos) << c.what << ": " << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SceneError,
    ::testing::Values(
        BadCase{"beta above 1", R"j({"fit": {"beta": 1.5}})j", "/fit/beta"},
        BadCase{"beta negative", R"j({"fit": {"beta": -0.1}})j", "/fit/beta"},
        BadCase{"beta not a number", R"j({"fit": {"beta": "big"}})j", "/fit/beta"},
        BadCase{"one-point polyline", R"j({"supports": [{"polyline": [[0, 0]]}]})j", "/supports/0/polyline"},
        BadCase{"zero-length polyline", R"j({"supports": [{"point": [0, 0]}, {"polyline": [[0, 0], [0, 0]]}]})j",
                "/supports/1/polyline"},
        BadCase{"polyline point malformed", R"j({"supports": [{"polyline": [[0, 0], [1]]}]})j", "/supports/0/polyline/1"},
        BadCase{"point outside the domain", R"j({"supports": [{"boundary": "outer"}, {"point": [5, 5]}]})j", "/supports/1"},
        BadCase{"unknown boundary", R"j({"supports": [{"boundary": "inner"}]})j", "/supports/0/boundary"},
        BadCase{"two kinds in one support", R"j({"supports": [{"boundary": "outer", "point": [0, 0]}]})j", "/supports/0"},
        BadCase{"empty supports", R"j({"supports": []})j", "/supports"},
        BadCase{"negative density", R"j({"material": {"density": -1}})j", "/material/density"},
        BadCase{"zero thickness", R"j({"material": {"thickness": 0}})j", "/material/thickness"},
        BadCase{"zero gravity", R"j({"material": {"gravity": 0}})j", "/material/gravity"},
        BadCase{"unknown loads", R"j({"loads": "lumped"})j", "/loads"},
        BadCase{"no target", R"j({"target": null})j", "/target"},
        BadCase{"two targets", R"j({"target": {"mesh": "a.obj"}})j", "/target"},
        BadCase{"bad expression", R"j({"target": {"function": "1 + * z"}})j", "/target/function"},
        BadCase{"no domain for a grid", R"j({"domain": null})j", "/domain"},
        BadCase{"domain point malformed", R"j({"domain": {"outer": [[0, 0], [1], [1, 1]]}})j", "/domain/outer/1"},
        BadCase{"grid nx zero", R"j({"form_diagram": {"grid": {"nx": 0}}})j", "/form_diagram/grid/nx"},
        BadCase{"grid ny not an integer", R"j({"form_diagram": {"grid": {"ny": 2.5}}})j", "/form_diagram/grid/ny"},
        BadCase{"two form diagrams", R"j({"form_diagram": {"grid": {}, "file": "a.json"}})j", "/form_diagram"},
        BadCase{"generate alpha 1", R"j({"form_diagram": {"generate": {"alpha": 1}}})j", "/form_diagram/generate/alpha"},
        BadCase{"generate crease angle 90", R"j({"form_diagram": {"generate": {"crease_angle_deg": 90}}})j",
                "/form_diagram/generate/crease_angle_deg"},
        BadCase{"generate too few vertices", R"j({"form_diagram": {"generate": {"vertices": 3}}})j",
                "/form_diagram/generate/vertices"},
        BadCase{"blocks count 1", R"j({"blocks": {"count": 1}})j", "/blocks/count"},
        BadCase{"blocks negative thickness", R"j({"blocks": {"thickness": -0.1}})j", "/blocks/thickness"},
        BadCase{"straight corner angle 90", R"j({"blocks": {"straight_corner_deg": 90}})j", "/blocks/straight_corner_deg"},
        BadCase{"straight corner angle a string", R"j({"blocks": {"straight_corner_deg": "20"}})j", "/blocks/straight_corner_deg"},
        BadCase{"unknown descent", R"j({"fit": {"descent": "newton"}})j", "/fit/descent"},
        BadCase{"unknown reciprocal method", R"j({"fit": {"reciprocal_method": "lsq"}})j", "/fit/reciprocal_method"},
        BadCase{"move_form not a bool", R"j({"fit": {"move_form": 1}})j", "/fit/move_form"},
        BadCase{"fit not an object", R"j({"fit": 3})j", "/fit"},
        BadCase{"name not a string", R"j({"name": 7})j", "/name"}),
    [](const ::testing::TestParamInfo<BadCase>& i) {
      std::string n = i.param.what;
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

TEST(Scene, MalformedJsonNamesTheFile) {
  try {
    parse_scene("{\"target\": ", kFile);
    ADD_FAILURE() << "no InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind(kFile + ": /: ", 0), 0u) << e.what();
  }
  EXPECT_THROW(parse_scene("[1, 2]", kFile), InvalidInput);  // not an object
}

TEST(Scene, SceneBuiltInCodeIsNamedScene) {
  auto j = minimal();
  j["fit"] = {{"beta", 2}};
  const std::string msg = error_of(j, "");
  EXPECT_EQ(msg.rfind("<scene>: /fit/beta: ", 0), 0u) << msg;
}

// ---- unknown keys are warnings with their path --------------------------------------------

TEST(Scene, UnknownKeysBecomeWarningsWithTheirPath) {
  auto j = minimal();
  j.merge_patch(nlohmann::json::parse(R"j({
    "verify": true,
    "fit": {"betta": 0.2},
    "material": {"colour": "red"},
    "form_diagram": {"grid": {"nz": 3}},
    "target": {"scale": 2}
  })j"));
  const Scene s = parse(j);
  EXPECT_EQ(s.warnings.size(), 5u);
  for (const char* p : {"/verify", "/fit/betta", "/material/colour", "/form_diagram/grid/nz", "/target/scale"})
    EXPECT_TRUE(has_warning(s, std::string(p) + ": unknown key")) << p;
  // nested under generate/heuristics too
  auto g = minimal();
  g["form_diagram"] = nlohmann::json::parse(R"j({"generate": {"heuristics": {"bogus": true}, "speed": 1}})j");
  const Scene sg = parse(g);
  EXPECT_TRUE(has_warning(sg, "/form_diagram/generate/heuristics/bogus")) << sg.warnings.size();
  EXPECT_TRUE(has_warning(sg, "/form_diagram/generate/speed")) << sg.warnings.size();
  // the rest of the scene is still parsed
  EXPECT_EQ(s.fit.reciprocal.beta, ReciprocalOptions{}.beta);
}

// ---- --set overrides ----------------------------------------------------------------------

TEST(SceneOverrides, SetValuesReachTheModel) {
  const std::string text = minimal().dump();
  const std::string out = apply_overrides(
      text, {"fit.beta=0.3", "form_diagram.grid.nx=7", "material.density=2500", "loads=projected", "name=renamed",
             "blocks.count=3"},
      kFile);
  const Scene s = parse_scene(out, kFile);
  EXPECT_EQ(s.fit.reciprocal.beta, 0.3);                 // new objects created on the way
  EXPECT_EQ(std::get<GridSpec>(s.form).nx, 7);
  EXPECT_EQ(std::get<GridSpec>(s.form).ny, 20);
  EXPECT_EQ(s.material.density_kg_m3, 2500.0);
  EXPECT_EQ(s.loads, LoadModel::Projected);              // a bare string needs no quotes
  EXPECT_EQ(s.name, "renamed");
  EXPECT_EQ(s.blocks.count, 3);
  EXPECT_NEAR(s.fit.rho_N_per_m2, 2500 * 9.81 * 0.05, 1e-9);
}

TEST(SceneOverrides, ValuesAreJsonAndArraysAreIndexed) {
  auto j = minimal();
  j["supports"] = nlohmann::json::parse(R"j([{"boundary": "outer"}, {"point": [0, 0]}])j");
  const std::string out = apply_overrides(
      j.dump(), {"supports.0.boundary=all", "supports.1.point=[0.25, -0.5]", "fit.move_form=false", "name=\"42\""}, kFile);
  const auto o = nlohmann::json::parse(out);
  EXPECT_EQ(o["supports"][0]["boundary"], "all");
  EXPECT_EQ(o["supports"][1]["point"], nlohmann::json::parse("[0.25, -0.5]"));
  EXPECT_EQ(o["fit"]["move_form"], false);
  EXPECT_EQ(o["name"], "42");  // a JSON string stays a string
  const Scene s = parse_scene(out, kFile);
  EXPECT_EQ(s.supports[0].kind, SupportSpec::Kind::BoundaryAll);
  EXPECT_EQ(s.supports[1].points[0], Eigen::Vector2d(0.25, -0.5));
  EXPECT_FALSE(s.fit.move_form);
  // a number becomes a number: "fit.patience=3" is an integer, "name=3" fails the string check
  const std::string bad = apply_overrides(j.dump(), {"name=3"}, kFile);
  try {
    parse_scene(bad, kFile);
    ADD_FAILURE() << "no InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("/name"), std::string::npos) << e.what();
  }
}

TEST(SceneOverrides, NoOverridesLeaveTheTextUntouched) {
  const std::string text = "  {not even json";
  EXPECT_EQ(apply_overrides(text, {}, kFile), text);
}

TEST(SceneOverrides, MalformedOverridesThrow) {
  auto j = minimal();
  j["supports"] = nlohmann::json::parse(R"j([{"boundary": "outer"}])j");
  const std::string text = j.dump();
  for (const char* s : {"novalue", "=3", "fit..beta=1", ".beta=1", "supports.x.boundary=all",
                        "supports.5.boundary=all"})
    EXPECT_THROW(apply_overrides(text, {s}, kFile), InvalidInput) << s;
  // the error of an override names the override or the file
  try {
    apply_overrides(text, {"supports.5.boundary=all"}, kFile);
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(kFile), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("supports.5.boundary"), std::string::npos) << e.what();
  }
  try {
    apply_overrides(text, {"novalue"}, kFile);
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("novalue"), std::string::npos) << e.what();
  }
  // malformed scene text with overrides: named by the file
  try {
    apply_overrides("{oops", {"a=1"}, kFile);
    ADD_FAILURE() << "no InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(kFile), std::string::npos) << e.what();
  }
}

TEST(SceneOverrides, TrailingEmptyPathElementIsMalformed) {
  // "fit.=1" has an empty last path element, like "fit..beta=1" an empty middle one
  const std::string text = minimal().dump();
  for (const char* s : {"fit.=1", "fit.beta.=1"})
    EXPECT_THROW(apply_overrides(text, {s}, kFile), InvalidInput) << s;
}

TEST(SceneOverrides, OverriddenValuesAreValidatedWithTheirPath) {
  const std::string out = apply_overrides(minimal().dump(), {"fit.beta=2"}, kFile);
  const std::string msg = error_of(nlohmann::json::parse(out));
  EXPECT_EQ(msg.rfind(kFile + ": /fit/beta: ", 0), 0u) << msg;
}

TEST(SceneOverrides, LoadSceneAppliesOverridesToTheFile) {
  const fs::path dir = temp_dir();
  const fs::path file = dir / "ov.json";
  std::ofstream(file) << kMinimal;
  const Scene s = load_scene(file.string(), {"fit.max_iterations=3", "fit.hausdorff_refine=2"});
  EXPECT_EQ(s.name, "ov");
  EXPECT_EQ(s.path, file.string());
  EXPECT_EQ(s.fit.max_iterations, 3);
  EXPECT_EQ(s.hausdorff_refine.value_or(-1), 2);
  EXPECT_THROW(load_scene((dir / "missing.json").string()), IoError);
  fs::remove_all(dir);
}
