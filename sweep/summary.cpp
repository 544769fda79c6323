// A sweep's results.jsonl → summary.csv, summary.md and SVG plots (sweep.h write_summaries).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "sweep/sweep.h"

namespace masonry::sweep {

namespace fs = std::filesystem;

std::optional<bool> collapsed(const Json& report) {
  if (!report.is_object()) return std::nullopt;
  if (report.contains("stable") && report["stable"].is_boolean()) return !report["stable"].get<bool>();
  if (report.contains("static_equilibrium") && report["static_equilibrium"].is_boolean())
    return !report["static_equilibrium"].get<bool>();
  return std::nullopt;
}

namespace {

const char* kLoadKeys[] = {"collapse_load_factor", "critical_tilt_factor", "static_load_factor"};
const char* kColours[] = {"#06c", "#c33", "#393", "#e80", "#639", "#099", "#963", "#c3c"};

std::string fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

std::string value_text(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::string csv_cell(const Json& v) {
  if (v.is_null()) return "";
  std::string t = v.is_string() ? v.get<std::string>() : v.dump();
  if (t.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (char c : t) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return t;
}

std::string xml(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return o;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Plot {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false, lines = true, legend_right = false;
  std::optional<std::pair<double, double>> y_range;
  std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> series;
};

std::string svg(const Plot& p) {
  const double W = 680, H = 440, L = 70, R = 20, T = 34, B = 50;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& [n, pts] : p.series)
    for (const auto& [x, y] : pts) {
      const double X = p.log_x ? std::log10(x) : x, Y = p.log_y ? std::log10(y) : y;
      x0 = std::min(x0, X), x1 = std::max(x1, X), y0 = std::min(y0, Y), y1 = std::max(y1, Y);
    }
  if (p.y_range) y0 = p.y_range->first, y1 = p.y_range->second;
  if (!(x1 > x0)) x0 -= 0.5, x1 += 0.5;
  if (!(y1 > y0)) y0 -= 0.5, y1 += 0.5;
  if (p.log_x) x0 = std::floor(x0), x1 = std::ceil(x1);
  if (p.log_y) y0 = std::floor(y0), y1 = std::ceil(y1);
  auto X = [&](double x) { return L + ((p.log_x ? std::log10(x) : x) - x0) / (x1 - x0) * (W - L - R); };
  auto Y = [&](double y) { return H - B - ((p.log_y ? std::log10(y) : y) - y0) / (y1 - y0) * (H - T - B); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << L << "\" y=\"18\" font-size=\"13\">" << xml(p.title) << "</text>\n";
  for (int i = 0; i <= 5; ++i) {  // ticks
    const double fx = x0 + (x1 - x0) * i / 5, fy = y0 + (y1 - y0) * i / 5;
    const double vx = p.log_x ? std::pow(10, fx) : fx, vy = p.log_y ? std::pow(10, fy) : fy;
    s << "<line x1=\"" << X(vx) << "\" y1=\"" << T << "\" x2=\"" << X(vx) << "\" y2=\"" << H - B << "\" stroke=\"#ddd\"/>"
      << "<text x=\"" << X(vx) - 14 << "\" y=\"" << H - B + 16 << "\">" << fmt(vx, 3) << "</text>\n";
    s << "<line x1=\"" << L << "\" y1=\"" << Y(vy) << "\" x2=\"" << W - R << "\" y2=\"" << Y(vy) << "\" stroke=\"#ddd\"/>"
      << "<text x=\"" << L - 6 << "\" y=\"" << Y(vy) + 4 << "\" text-anchor=\"end\">" << fmt(vy, 3) << "</text>\n";
  }
  s << "<text x=\"" << (W + L) / 2 - 60 << "\" y=\"" << H - 12 << "\">" << xml(p.x_label) << "</text>\n";
  s << "<text transform=\"translate(14," << (H - B + T) / 2 + 40 << ") rotate(-90)\">" << xml(p.y_label) << "</text>\n";
  int k = 0;
  for (const auto& [name, pts] : p.series) {
    const char* c = kColours[k % 8];
    if (p.lines && pts.size() > 1) {
      s << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" points=\"";
      for (const auto& [x, y] : pts) s << X(x) << "," << Y(y) << " ";
      s << "\"/>\n";
    }
    for (const auto& [x, y] : pts) s << "<circle cx=\"" << X(x) << "\" cy=\"" << Y(y) << "\" r=\"3\" fill=\"" << c << "\"/>\n";
    s << "<text x=\"" << (p.legend_right ? W - R - 10 : L + 10) << "\" y=\"" << T + 14 + 14 * k << "\" fill=\"" << c
      << (p.legend_right ? "\" text-anchor=\"end\">" : "\">") << xml(name) << "</text>\n";
    ++k;
  }
  s << "</svg>\n";
  return s.str();
}

struct Row {
  const Json* line;
  std::string series;
};

// series label: scene, stage and the grid parameters that are not numbers (e.g. a preset)
// The scene entry a results line names (s.scenes.end(): none, e.g. a line of an edited sweep).
std::vector<SceneEntry>::const_iterator scene_of(const Sweep& s, const Json& line) {
  const std::string label = line.value("scene", "");
  return std::find_if(s.scenes.begin(), s.scenes.end(), [&](const SceneEntry& e) { return e.label == label; });
}

std::string series_of(const Sweep& s, const Json& line, const std::string& axis) {
  std::string label = line.value("scene", "") + " · " + line.value("stage", "");
  for (const auto& k : s.grid_keys)
    if (k != axis && line["params"].contains(k) && line["params"][k].is_string()) label += " · " + k + "=" + line["params"][k].get<std::string>();
  return label;
}

void save(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

}  // namespace

void write_summaries(const Sweep& s, const std::vector<Json>& results, const Json& run_info, const fs::path& out) {
  std::vector<const Json*> rows;
  for (const auto& r : results) rows.push_back(&r);
  std::sort(rows.begin(), rows.end(), [](const Json* a, const Json* b) { return (*a)["job"].get<int>() < (*b)["job"].get<int>(); });
  std::vector<std::string> keys = s.grid_keys;
  keys.insert(keys.end(), s.sample_keys.begin(), s.sample_keys.end());

  // summary.csv: one row per job; report columns = the union of top-level scalars
  std::vector<std::string> fixed = {"job", "scene", "stage"};
  std::vector<std::string> tail = {"seed", "status", "exit_code", "error", "wall_s", "cpu_s", "host", "rank", "collapsed"};
  std::set<std::string> taken(fixed.begin(), fixed.end());
  taken.insert(keys.begin(), keys.end());
  taken.insert(tail.begin(), tail.end());
  std::vector<std::string> report_cols;
  for (const Json* r : rows)
    if ((*r)["report"].is_object())
      for (const auto& [k, v] : (*r)["report"].items())
        if (v.is_primitive() && !taken.count(k)) taken.insert(k), report_cols.push_back(k);
  std::ostringstream csv;
  bool first = true;
  for (const auto& group : {fixed, keys, tail, report_cols})
    for (const auto& c : group) csv << (first ? "" : ",") << csv_cell(c), first = false;
  csv << "\n";
  for (const Json* r : rows) {
    const Json& j = *r;
    std::vector<Json> cells = {j["job"], j["scene"], j["stage"]};
    for (const auto& k : keys) cells.push_back(j["params"].contains(k) ? j["params"][k] : Json());
    for (const auto& t : tail) {
      if (t == "collapsed") {
        const auto c = collapsed(j["report"]);
        cells.push_back(c ? Json(*c) : Json());
      } else {
        cells.push_back(j.contains(t) ? j[t] : Json());
      }
    }
    for (const auto& k : report_cols) cells.push_back(j["report"].is_object() && j["report"].contains(k) ? j["report"][k] : Json());
    for (std::size_t i = 0; i < cells.size(); ++i) csv << (i ? "," : "") << csv_cell(cells[i]);
    csv << "\n";
  }
  save(out / "summary.csv", csv.str());

  std::ostringstream md;
  int ok = 0, failed = 0, timeout = 0;
  for (const Json* r : rows) {
    const std::string st = (*r).value("status", "");
    (st == "ok" ? ok : st == "timeout" ? timeout : failed)++;
  }
  md << "# Sweep " << s.name << "\n\n" << s.jobs.size() << " jobs planned, " << rows.size() << " finished: " << ok << " ok, " << failed
     << " failed, " << timeout << " timed out. Last invocation: " << run_info.value("run", 0) << " jobs on "
     << run_info.value("ranks", 1) << " rank(s) × " << run_info.value("slots_per_rank", 1) << " slot(s) in "
     << fmt(run_info.value("wall_s", 0.0)) << " s wall (" << fmt(run_info.value("jobs_per_s", 0.0)) << " jobs/s).\n\n";
  md << "Verdict per job: formwork/run/simulate `stable`; verify the rigid-block LP's `static_equilibrium`.\n\n";

  // per scene × stage
  md << "| scene | stage | jobs | ok | failed | timed out | collapsed | median wall s | median CPU s |\n|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::pair<int, int>, std::vector<const Json*>> by;
  for (const Json* r : rows) {
    const Json& j = *r;
    const auto it = scene_of(s, j);
    const auto st = std::find_if(s.stages.begin(), s.stages.end(), [&](const Stage& e) { return e.name == j.value("stage", ""); });
    by[{static_cast<int>(it - s.scenes.begin()), static_cast<int>(st - s.stages.begin())}].push_back(r);
  }
  for (const auto& [key, js] : by) {
    int o = 0, f = 0, t = 0, c = 0;
    std::vector<double> wall, cpu;
    for (const Json* r : js) {
      const std::string st = r->value("status", "");
      (st == "ok" ? o : st == "timeout" ? t : f)++;
      if (st == "ok") {
        wall.push_back(r->value("wall_s", 0.0)), cpu.push_back(r->value("cpu_s", 0.0));
        if (collapsed((*r)["report"]).value_or(false)) ++c;
      }
    }
    md << "| " << (key.first < static_cast<int>(s.scenes.size()) ? s.scenes[static_cast<std::size_t>(key.first)].label : "?") << " | "
       << (key.second < static_cast<int>(s.stages.size()) ? s.stages[static_cast<std::size_t>(key.second)].name : "?") << " | " << js.size()
       << " | " << o << " | " << f << " | " << t << " | " << c << " | " << fmt(median(wall), 3) << " | " << fmt(median(cpu), 3) << " |\n";
  }

  // fragility: fraction collapsed against each numeric grid axis
  for (const auto& axis : s.grid_keys) {
    std::map<std::string, std::map<double, std::pair<int, int>>> frac;  // series → x → (collapsed, judged)
    for (const Json* r : rows) {
      const Json& j = *r;
      if (j.value("status", "") != "ok" || !j["params"].contains(axis) || !j["params"][axis].is_number()) continue;
      const auto c = collapsed(j["report"]);
      if (!c) continue;
      auto& cell = frac[series_of(s, j, axis)][j["params"][axis].get<double>()];
      cell.first += *c, cell.second += 1;
    }
    std::size_t distinct = 0;
    for (const auto& [n, m] : frac) distinct = std::max(distinct, m.size());
    if (distinct < 2) continue;
    Plot p;
    p.title = "Fraction collapsed against " + axis + " (" + s.name + ")";
    p.x_label = axis;
    p.y_label = "fraction collapsed";
    p.y_range = std::make_pair(0.0, 1.0);
    p.legend_right = true;
    md << "\n## Fraction collapsed against " << axis << "\n\n![fragility](fragility_" << axis << ".svg)\n\n| series |";
    std::set<double> xs;
    for (const auto& [n, m] : frac)
      for (const auto& [x, c] : m) xs.insert(x);
    for (double x : xs) md << " " << fmt(x) << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < xs.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& [n, m] : frac) {
      std::vector<std::pair<double, double>> pts;
      md << "| " << n << " |";
      for (double x : xs) {
        const auto it = m.find(x);
        if (it == m.end()) {
          md << " |";
          continue;
        }
        const double f = static_cast<double>(it->second.first) / it->second.second;
        pts.emplace_back(x, f);
        md << " " << fmt(f, 3) << " (" << it->second.second << ") |";
      }
      md << "\n";
      p.series.emplace_back(n, pts);
    }
    save(out / ("fragility_" + axis + ".svg"), svg(p));
  }

  // load-factor distributions
  for (const char* key : kLoadKeys) {
    std::map<std::string, std::vector<double>> vals;
    for (const Json* r : rows) {
      const Json& j = *r;
      if (j.value("status", "") != "ok" || !j["report"].is_object() || !j["report"].contains(key) || !j["report"][key].is_number()) continue;
      vals[series_of(s, j, "")].push_back(j["report"][key].get<double>());
    }
    if (vals.empty()) continue;
    md << "\n## " << key << "\n\n| series | n | min | median | max |\n|---|---|---|---|---|\n";
    Plot p;
    p.title = std::string("Distribution of ") + key + " (" + s.name + ")";
    p.x_label = key;
    p.y_label = "fraction of jobs ≤ x";
    p.y_range = std::make_pair(0.0, 1.0);
    for (auto& [n, v] : vals) {
      std::sort(v.begin(), v.end());
      md << "| " << n << " | " << v.size() << " | " << fmt(v.front()) << " | " << fmt(median(v)) << " | " << fmt(v.back()) << " |\n";
      std::vector<std::pair<double, double>> pts;
      for (std::size_t i = 0; i < v.size(); ++i) pts.emplace_back(v[i], static_cast<double>(i + 1) / static_cast<double>(v.size()));
      p.series.emplace_back(n, pts);
    }
    md << "\n![" << key << "](loads_" << key << ".svg)\n";
    save(out / (std::string("loads_") + key + ".svg"), svg(p));
  }

  // error against the scenes' references, against CPU time (a Pareto table per reference key)
  struct Acc {
    std::vector<double> cpu, err;
  };
  std::map<std::string, std::map<std::string, Acc>> acc;  // key → series → jobs
  std::ostringstream detail;
  for (const Json* r : rows) {
    const Json& j = *r;
    if (j.value("status", "") != "ok" || !j["report"].is_object()) continue;
    const auto it = scene_of(s, j);
    if (it == s.scenes.end()) continue;
    for (const auto& [k, ref] : it->reference.items()) {
      if (!j["report"].contains(k)) continue;
      double e = 0;
      if (ref.is_boolean() && j["report"][k].is_boolean()) {
        e = j["report"][k] == ref ? 0.0 : 1.0;  // a verdict: right or wrong
      } else if (ref.is_number() && j["report"][k].is_number()) {
        const double v = j["report"][k].get<double>(), rv = ref.get<double>();
        e = std::abs(v - rv) / std::max(std::abs(rv), 1e-300);
      } else {
        continue;
      }
      std::string series = j.value("stage", "");
      for (const auto& g : s.grid_keys)
        if (j["params"].contains(g) && j["params"][g].is_string()) series += " · " + g + "=" + j["params"][g].get<std::string>();
      Acc& a = acc[k][series];
      a.cpu.push_back(j.value("cpu_s", 0.0)), a.err.push_back(e);
      std::string params;
      for (const auto& [pk, pv] : j["params"].items()) params += (params.empty() ? "" : ", ") + pk + "=" + value_text(pv);
      detail << "| " << j["job"] << " | " << j.value("scene", "") << " | " << j.value("stage", "") << " | " << params << " | " << k << " | "
             << (ref.is_number() ? fmt(ref.get<double>(), 6) : ref.dump()) << " | "
             << (j["report"][k].is_number() ? fmt(j["report"][k].get<double>(), 6) : j["report"][k].dump()) << " | " << fmt(e, 3) << " | "
             << fmt(j.value("cpu_s", 0.0), 3) << " |\n";
    }
  }
  if (!acc.empty()) {
    md << "\n## Against the references\n\nError per job: |value − reference| / |reference| for numbers, 0 (right) or 1 (wrong) for "
          "verdicts. Pareto (per key): no other series has both a lower median CPU time and a lower median error.\n\n"
       << "| key | series | jobs | median CPU s | median error | max error | Pareto |\n|---|---|---|---|---|---|---|\n";
    Plot p;
    p.title = "Error against CPU time, numeric references (" + s.name + ")";
    p.x_label = "CPU time per job [s] (user + sys)";
    p.y_label = "relative error (floor 1e-6)";
    p.log_x = p.log_y = true;
    p.lines = false;
    p.legend_right = true;
    for (const auto& [key, by_series] : acc)
      for (const auto& [n, a] : by_series) {
        const double mc = median(a.cpu), me = median(a.err);
        bool pareto = true;
        for (const auto& [m, b] : by_series)
          if (m != n && median(b.cpu) < mc && median(b.err) < me) pareto = false;
        md << "| " << key << " | " << n << " | " << a.cpu.size() << " | " << fmt(mc, 3) << " | " << fmt(me, 3) << " | "
           << fmt(*std::max_element(a.err.begin(), a.err.end()), 3) << " | " << (pareto ? "yes" : "") << " |\n";
        bool numeric = false;
        for (const auto& sc : s.scenes)
          if (sc.reference.contains(key) && sc.reference[key].is_number()) numeric = true;
        if (!numeric) continue;
        std::vector<std::pair<double, double>> pts;
        for (std::size_t i = 0; i < a.cpu.size(); ++i) pts.emplace_back(std::max(a.cpu[i], 1e-3), std::max(a.err[i], 1e-6));
        p.series.emplace_back(n + " · " + key, pts);
      }
    if (!p.series.empty()) {
      md << "\n![time vs error](time_error.svg)\n";
      save(out / "time_error.svg", svg(p));
    }
    md << "\n| job | scene | stage | parameters | key | reference | value | error | CPU s |\n|---|---|---|---|---|---|---|---|---|\n"
       << detail.str();
  }

  // failures
  bool header = false;
  for (const Json* r : rows) {
    const Json& j = *r;
    if (j.value("status", "") == "ok") continue;
    if (!header) md << "\n## Failed jobs\n\n| job | scene | stage | parameters | status | error |\n|---|---|---|---|---|---|\n", header = true;
    std::string params;
    for (const auto& [k, v] : j["params"].items()) params += (params.empty() ? "" : ", ") + k + "=" + value_text(v);
    std::string err = j.value("error", "");
    std::replace(err.begin(), err.end(), '|', '/');
    md << "| " << j["job"] << " | " << j.value("scene", "") << " | " << j.value("stage", "") << " | " << params << " | "
       << j.value("status", "") << " | " << err << " |\n";
  }
  save(out / "summary.md", md.str());
}

}  // namespace masonry::sweep
