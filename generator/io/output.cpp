#include "generator/io/output.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "generator/core/errors.h"
#include "generator/core/input_file.h"
#include "generator/core/svg.h"

namespace masonry::gen {
namespace {

using namespace svg;

std::string legend(const Frame& fr, double fmin, double fmax, const std::string& what) {
  std::ostringstream s;
  const double y0 = fr.height - 50, x0 = fr.margin, w = std::min(300.0, fr.width - 2 * fr.margin);
  s << "<defs><linearGradient id=\"force\">";
  for (int i = 0; i <= 8; ++i) s << "<stop offset=\"" << px(i / 8.0) << "\" stop-color=\"" << colour(i / 8.0) << "\"/>";
  s << "</linearGradient></defs>\n";
  s << "<rect x=\"" << px(x0) << "\" y=\"" << px(y0) << "\" width=\"" << px(w)
    << "\" height=\"12\" fill=\"url(#force)\" stroke=\"black\" stroke-width=\"0.5\"/>\n";
  char lo[32], hi[32];
  std::snprintf(lo, sizeof lo, "%.3g", fmin);
  std::snprintf(hi, sizeof hi, "%.3g", fmax);
  s << "<text x=\"" << px(x0) << "\" y=\"" << px(y0 + 26) << "\" font-size=\"11\" font-family=\"sans-serif\">" << lo
    << "</text>\n<text x=\"" << px(x0 + w) << "\" y=\"" << px(y0 + 26)
    << "\" font-size=\"11\" font-family=\"sans-serif\" text-anchor=\"end\">" << hi << "</text>\n"
    << "<text x=\"" << px(x0) << "\" y=\"" << px(y0 + 40) << "\" font-size=\"11\" font-family=\"sans-serif\">"
    << what << " (log scale)</text>\n";
  return s.str();
}

Eigen::VectorXd horizontal_forces(const TnaTopology& topo, const ThrustNetwork& net) {
  Eigen::VectorXd f(static_cast<Eigen::Index>(topo.edges.size()));
  for (size_t e = 0; e < topo.edges.size(); ++e)
    f[e] = std::abs(net.w[e]) * (net.form.row(topo.edges[e][1]) - net.form.row(topo.edges[e][0])).norm();
  return f;
}

// Position of force f on a log scale from fmin to fmax, in [0, 1]; 0.5 when the range is empty
// or collapses in floating point (forces equal to rounding: log fmax == log fmin gave 0/0).
double log_t(double f, double fmin, double fmax) {
  const double span = std::log(fmax) - std::log(fmin);
  if (!(span > 1e-12) || !(f > 0) || !std::isfinite(f) || !std::isfinite(span)) return 0.5;
  return std::clamp((std::log(f) - std::log(fmin)) / span, 0.0, 1.0);
}

std::string edge_lines(const Eigen::MatrixX2d& P, const std::vector<std::array<int, 2>>& ab,
                       const Eigen::VectorXd& force, const Frame& fr, const std::vector<char>* dashed) {
  double fmin = INFINITY, fmax = 0;
  for (Eigen::Index e = 0; e < force.size(); ++e)
    if (force[e] > 0 && std::isfinite(force[e])) fmin = std::min(fmin, force[e]), fmax = std::max(fmax, force[e]);
  std::ostringstream s;
  for (size_t e = 0; e < ab.size(); ++e) {
    const double t = log_t(force[e], fmin, fmax);
    s << "<line x1=\"" << px(fr.x(P(ab[e][0], 0))) << "\" y1=\"" << px(fr.y(P(ab[e][0], 1))) << "\" x2=\""
      << px(fr.x(P(ab[e][1], 0))) << "\" y2=\"" << px(fr.y(P(ab[e][1], 1))) << "\" stroke=\"" << colour(t)
      << "\" stroke-width=\"" << px(0.6 + 2.6 * t) << "\"";
    if (dashed && (*dashed)[e]) s << " stroke-dasharray=\"5,3\"";
    s << "/>\n";
  }
  return s.str();
}

}  // namespace

std::string thrust_obj(const FormDiagram& form, const ThrustNetwork& net) {
  std::ostringstream s;
  s << "# masonry thrust network S: " << net.form.rows() << " vertices\n";
  for (Eigen::Index i = 0; i < net.form.rows(); ++i)
    s << "v " << num(net.form(i, 0)) << " " << num(net.form(i, 1)) << " " << num(net.z[i]) << "\n";
  for (size_t f = 0; f < form.faces.size(); ++f) {
    if (!form.face_loaded[f]) continue;
    s << "f";
    for (int v : form.faces[f]) s << " " << v + 1;
    s << "\n";
  }
  return s.str();
}

std::string diagrams_json(const FormDiagram& form, const TnaTopology& topo, const ThrustNetwork& net) {
  using Json = nlohmann::ordered_json;
  Json j;
  j["format"] = "masonry-diagrams/1";
  Json verts = Json::array(), edges = Json::array(), dverts = Json::array(), dedges = Json::array();
  for (Eigen::Index i = 0; i < net.form.rows(); ++i)
    verts.push_back({{"xyz", {net.form(i, 0), net.form(i, 1), net.z[i]}},
                     {"supported", static_cast<bool>(form.supported[i])},
                     {"load", net.loads.size() ? net.loads[i] : 0.0}});
  for (size_t e = 0; e < topo.edges.size(); ++e) {
    const auto [a, b] = topo.edges[e];
    const Eigen::Vector3d d(net.form(b, 0) - net.form(a, 0), net.form(b, 1) - net.form(a, 1), net.z[b] - net.z[a]);
    edges.push_back({{"vertices", {a, b}},
                     {"open", static_cast<bool>(topo.open_edge[e])},
                     {"w", net.w[e]},
                     {"horizontal_force", net.w[e] * d.head<2>().norm()},
                     {"axial_force", net.w[e] * d.norm()},
                     {"dual", {topo.dual_edges[e][0], topo.dual_edges[e][1]}}});
  }
  for (Eigen::Index i = 0; i < net.dual.rows(); ++i)
    dverts.push_back({{"xy", {net.dual(i, 0), net.dual(i, 1)}},
                      {"kind", i < topo.num_faces ? "face" : "open_chain"},
                      {"source", i < topo.num_faces ? i : i - topo.num_faces}});
  j["form"] = {{"vertices", verts}, {"faces", form.faces}, {"edges", edges}};
  Json chains = Json::array();
  for (const auto& c : topo.chains) chains.push_back(c);
  j["force"] = {{"frame", "parallel: e*_e = U[dual[0]] - U[dual[1]] = w_e (v_j - v_i)"},
                {"vertices", dverts},
                {"open_chains", chains}};
  return j.dump(1) + "\n";
}

std::string form_svg(const FormDiagram& form, const TnaTopology& topo, const ThrustNetwork& net) {
  const Frame fr(net.form);
  const Eigen::VectorXd f = horizontal_forces(topo, net);
  std::ostringstream s;
  s << svg_header(fr, "form diagram");
  s << edge_lines(net.form, topo.edges, f, fr, &topo.open_edge);
  for (Eigen::Index v = 0; v < net.form.rows(); ++v)
    if (form.supported[v])
      s << "<rect x=\"" << px(fr.x(net.form(v, 0)) - 3) << "\" y=\"" << px(fr.y(net.form(v, 1)) - 3)
        << "\" width=\"6\" height=\"6\" fill=\"black\"/>\n";
  const double fmin = f.size() ? f.minCoeff() : 0, fmax = f.size() ? f.maxCoeff() : 0;
  s << legend(fr, fmin, fmax, "horizontal force |e*| [N]; squares: supports; dashed: open edges");
  s << "</svg>\n";
  return s.str();
}

std::string force_svg(const FormDiagram&, const TnaTopology& topo, const ThrustNetwork& net) {
  // draw in the paper's convention: rotate the parallel frame back by +90° (x, y) -> (-y, x)
  Eigen::MatrixX2d P(net.dual.rows(), 2);
  P.col(0) = -net.dual.col(1);
  P.col(1) = net.dual.col(0);
  const Frame fr(P);
  const Eigen::VectorXd f = horizontal_forces(topo, net);
  std::ostringstream s;
  s << svg_header(fr, "force diagram");
  s << edge_lines(P, topo.dual_edges, f, fr, &topo.open_edge);
  for (Eigen::Index v = topo.num_faces; v < P.rows(); ++v)
    s << "<circle cx=\"" << px(fr.x(P(v, 0))) << "\" cy=\"" << px(fr.y(P(v, 1)))
      << "\" r=\"4\" fill=\"none\" stroke=\"black\"/>\n";
  const double fmin = f.size() ? f.minCoeff() : 0, fmax = f.size() ? f.maxCoeff() : 0;
  s << legend(fr, fmin, fmax, "|e*| [N]; circles: open-chain vertices; dashed: open edges");
  s << "</svg>\n";
  return s.str();
}

namespace {
constexpr const char* kMarker = ".masonry-output";
}  // namespace

void AtomicOutputDir::check(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& inputs) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw InvalidInput("--out: empty path");
  const std::string shown = shown_path(dir.string());
  // room for the files inside (plates/plate_01.3mf) and the staging suffix (.partial-PID)
  if (dir.string().size() > kMaxPathLength - 256)
    throw InvalidInput("--out " + shown + ": path longer than " + std::to_string(kMaxPathLength - 256) + " characters");
  for (const auto& part : dir)
    if (part.string().size() > 230)
      throw InvalidInput("--out " + shown + ": a folder name longer than 230 characters (the file system allows 255, the staging folder adds 25)");
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  if (fs::exists(out) && !fs::is_directory(out))
    throw InvalidInput("--out " + dir.string() + ": exists and is not a folder");
  if (fs::is_directory(out) && !fs::is_empty(out, ec) && !fs::exists(out / kMarker))
    throw InvalidInput("--out " + dir.string() + ": a folder with other files (not an earlier masonry output: no " + kMarker +
                       "); its contents would be replaced: choose a new or empty folder");
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    const fs::path p = fs::weakly_canonical(fs::absolute(in, ec), ec);
    const auto rel = p.lexically_relative(out);
    if (p == out || (!rel.empty() && *rel.begin() != ".."))
      throw InvalidInput("--out " + dir.string() + ": contains the input " + in.string() +
                         ", which the new output would replace: choose another folder");
  }
  // Can the folder be made? Try it now (and undo it) rather than after minutes of work.
  fs::path existing = out.parent_path();
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.root_path()) existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw IoError("--out " + shown + ": " + existing.string() + " is not a folder");
  const fs::path probe = out.parent_path() / (".masonry-probe-" + std::to_string(::getpid()));
  if (!fs::create_directories(probe, ec) || ec) {
    const std::string why = ec.message();
    for (fs::path p = probe; !p.empty() && p != existing && p != p.root_path(); p = p.parent_path()) fs::remove(p, ec);
    throw IoError("--out " + shown + ": cannot create a folder in " + existing.string() + " (" + why + ")");
  }
  for (fs::path p = probe; !p.empty() && p != existing && p != p.root_path(); p = p.parent_path()) fs::remove(p, ec);
}

AtomicOutputDir::AtomicOutputDir(std::filesystem::path dir) : dir_(std::move(dir)) {
  namespace fs = std::filesystem;
  const fs::path parent = dir_.has_parent_path() ? dir_.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  std::string name = ".";  // (built up piecewise: GCC 12 -Wrestrict false positive on "." + s)
  name += dir_.filename().string();
  name += ".partial-";
  name += std::to_string(::getpid());
  staging_ = parent / name;
  fs::remove_all(staging_, ec);
  if (!fs::create_directories(staging_, ec) || ec)
    throw IoError(staging_.string() + ": cannot create output folder (" + ec.message() + ")");
}

AtomicOutputDir::~AtomicOutputDir() {
  std::error_code ec;
  if (!committed_) std::filesystem::remove_all(staging_, ec);
}

void AtomicOutputDir::write(const std::string& name, const std::string& content) {
  const auto p = staging_ / name;
  std::error_code ec;
  std::filesystem::create_directories(p.parent_path(), ec);  // names may contain subfolders
  std::ofstream out(p, std::ios::binary);
  out << content;
  if (!out) throw IoError(p.string() + ": cannot write");
}

void AtomicOutputDir::commit() {
  namespace fs = std::filesystem;
  std::error_code ec;
  write(kMarker, "masonry output folder: replaced whole by the next run that writes here\n");
  if (!fs::exists(dir_)) {
    fs::rename(staging_, dir_, ec);
    if (ec) throw IoError(dir_.string() + ": cannot create output folder (" + ec.message() + ")");
    committed_ = true;
    return;
  }
  if (!fs::is_directory(dir_)) throw IoError(dir_.string() + ": exists and is not a folder");
  if (!fs::is_empty(dir_, ec) && !fs::exists(dir_ / kMarker))
    throw IoError(dir_.string() + ": not an earlier masonry output (no " + kMarker + "): left untouched");
  // one atomic exchange: dir_ gets the new files, staging_ the old ones (then deleted)
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) != 0) {
    const int err = errno;
    if (err != EINVAL && err != ENOSYS && err != ENOTSUP)
      throw IoError(dir_.string() + ": cannot replace the output folder (" + std::strerror(err) + ")");
    // no exchange on this file system: the old folder aside, the new one in, then delete
    const fs::path old = staging_.string() + "-old";
    fs::rename(dir_, old, ec);
    if (ec) throw IoError(dir_.string() + ": cannot replace the output folder (" + ec.message() + ")");
    fs::rename(staging_, dir_, ec);
    if (ec) {
      std::error_code ec2;
      fs::rename(old, dir_, ec2);  // put the previous contents back
      throw IoError(dir_.string() + ": cannot replace the output folder (" + ec.message() + ")");
    }
    fs::create_directories(staging_, ec);
    fs::rename(old, staging_ / "old", ec);
  }
  committed_ = true;
  fs::remove_all(staging_, ec);  // the previous contents
}

}  // namespace masonry::gen
