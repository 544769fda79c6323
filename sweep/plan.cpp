// Sweep files → jobs (sweep.h): parsing, the grid × samples expansion, seeds, key-path checks.
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "generator/core/errors.h"
#include "generator/core/input_file.h"
#include "generator/core/json_reader.h"
#include "generator/core/limits.h"
#include "generator/io/scene.h"
#include "sim/assembly_scene.h"
#include "sweep/sweep.h"

namespace masonry::sweep {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

namespace {

constexpr int kMaxJobs = 1000000;

[[noreturn]] void fail(const std::string& file, const std::string& where, const std::string& what) {
  throw InvalidInput(file + ": " + where + ": " + what);
}

// 12 significant digits: 0.6 + 3 * 0.1 is written 0.9, not 0.9000000000000001
double tidy(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

// A reproducible stream of uniform numbers in [0, 1): splitmix64 of a counter.
struct Draws {
  std::uint64_t state;
  double uniform() { return static_cast<double>(splitmix64(state++) >> 11) * 0x1.0p-53; }
  double normal() {  // Box–Muller
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
};

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

double finite(const Json& v, const std::string& file, const std::string& where) {
  if (!v.is_number()) fail(file, where, "expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(file, where, "expected a finite number");
  return d;
}

void only(const Json& j, const std::set<std::string>& keys, const std::string& file, const std::string& where) {
  for (const auto& [k, v] : j.items())
    if (!keys.count(k)) fail(file, where + "/" + k, "unknown key");
}

// One random draw from {"uniform": [a, b]} | {"normal": [mean, sd]} | {"choice": [...]}.
Json draw(const Json& d, Draws& r, const std::string& file, const std::string& where) {
  if (d.contains("uniform")) {
    const Json& u = d["uniform"];
    if (!u.is_array() || u.size() != 2) fail(file, where + "/uniform", "expected [min, max]");
    const double a = finite(u[0], file, where + "/uniform/0"), b = finite(u[1], file, where + "/uniform/1");
    if (!(a <= b)) fail(file, where + "/uniform", "min > max");
    return tidy(a + (b - a) * r.uniform());
  }
  if (d.contains("normal")) {
    const Json& n = d["normal"];
    if (!n.is_array() || n.size() != 2) fail(file, where + "/normal", "expected [mean, standard deviation]");
    const double m = finite(n[0], file, where + "/normal/0"), sd = finite(n[1], file, where + "/normal/1");
    if (sd < 0) fail(file, where + "/normal/1", "standard deviation < 0");
    return tidy(m + sd * r.normal());
  }
  const Json& c = d["choice"];
  if (!c.is_array() || c.empty()) fail(file, where + "/choice", "expected a non-empty list");
  return c[std::min<std::size_t>(c.size() - 1, static_cast<std::size_t>(r.uniform() * static_cast<double>(c.size())))];
}

bool is_distribution(const Json& d) { return d.is_object() && (d.contains("uniform") || d.contains("normal") || d.contains("choice")); }

void check_distribution(const Json& d, const std::string& file, const std::string& where, bool with_samples) {
  std::set<std::string> keys = {"uniform", "normal", "choice"};
  if (with_samples) keys.insert("samples");
  only(d, keys, file, where);
  if (d.contains("uniform") + d.contains("normal") + d.contains("choice") != 1)
    fail(file, where, "give exactly one of uniform, normal, choice");
}

// The values of one grid parameter.
std::vector<Json> grid_values(const Json& p, std::uint64_t seed, const std::string& file, const std::string& where) {
  std::vector<Json> out;
  if (p.is_array()) {
    if (p.empty()) fail(file, where, "empty list");
    for (const auto& v : p) out.push_back(v);
    return out;
  }
  if (!p.is_object()) fail(file, where, "expected a list, a range {from, to, step|count} or a distribution {uniform|normal|choice, samples}");
  if (is_distribution(p)) {
    check_distribution(p, file, where, true);
    if (!p.contains("samples")) fail(file, where + "/samples", "missing (how many values to draw)");
    if (!p["samples"].is_number_integer() || p["samples"].get<long long>() <= 0)
      fail(file, where + "/samples", "expected a whole number > 0");
    const long long n = p["samples"].get<long long>();
    if (n > kMaxJobs) fail(file, where + "/samples", "more than " + std::to_string(kMaxJobs));
    Draws r{splitmix64(seed ^ fnv1a(where))};
    for (long long i = 0; i < n; ++i) out.push_back(draw(p, r, file, where));
    return out;
  }
  only(p, {"from", "to", "step", "count"}, file, where);
  if (!p.contains("from") || !p.contains("to")) fail(file, where, "a range needs from and to");
  const double a = finite(p["from"], file, where + "/from"), b = finite(p["to"], file, where + "/to");
  if (p.contains("step") == p.contains("count")) fail(file, where, "give exactly one of step, count");
  if (p.contains("count")) {
    if (!p["count"].is_number_integer() || p["count"].get<long long>() <= 0) fail(file, where + "/count", "expected a whole number > 0");
    const long long n = p["count"].get<long long>();
    if (n > kMaxJobs) fail(file, where + "/count", "more than " + std::to_string(kMaxJobs));
    if (n == 1) return {tidy(a)};
    for (long long i = 0; i < n; ++i) out.push_back(tidy(a + (b - a) * static_cast<double>(i) / static_cast<double>(n - 1)));
    return out;
  }
  const double step = finite(p["step"], file, where + "/step");
  if (step == 0 || (b - a) / step < 0) fail(file, where, "empty range (step 0, or pointing away from `to`)");
  const double n = std::floor((b - a) / step + 1e-9) + 1;
  if (n > kMaxJobs) fail(file, where, "more than " + std::to_string(kMaxJobs) + " values");
  for (long long i = 0; i < static_cast<long long>(n); ++i) out.push_back(tidy(a + step * static_cast<double>(i)));
  return out;
}

Stage parse_stage(const Json& j, const std::string& file, const std::string& where) {
  Stage s;
  if (j.is_string()) {
    s.command = j.get<std::string>();
  } else if (j.is_object()) {
    if (!j.contains("command") || !j["command"].is_string()) fail(file, where + "/command", "missing (form, fit, blocks, verify, run or simulate)");
    s.command = j["command"].get<std::string>();
  } else {
    fail(file, where, "expected a command name or {\"command\": ..., options}");
  }
  static const std::set<std::string> commands = {"form", "fit", "blocks", "verify", "run", "simulate"};
  if (!commands.count(s.command)) fail(file, where + "/command", "'" + s.command + "': expected form, fit, blocks, verify, run or simulate");
  // option → (CLI flag, commands that take it, allowed values; empty = any)
  struct Opt {
    std::string flag;
    std::set<std::string> commands, values;
    bool flag_only = false;
  };
  static const std::map<std::string, Opt> options = {
      {"protocol", {"--protocol", {"simulate"}, {"formwork", "point-load", "tilt"}}},
      {"preset", {"--preset", {"simulate"}, {"screening", "reference"}}},
      {"block", {"--block", {"simulate"}, {}}},
      {"load", {"--load", {"verify"}, {}}},
      {"lp_solver", {"--lp-solver", {"verify"}, {"interior-point", "simplex"}}},
      {"pyramid_sides", {"--pyramid-sides", {"verify"}, {}}},
      {"formats", {"--formats", {"run", "blocks"}, {}}},
      {"count", {"--count", {"blocks"}, {}}},
      {"retry", {"--retry", {"fit", "blocks", "run"}, {}, true}},
      {"no_hausdorff", {"--no-hausdorff", {"fit"}, {}, true}},
      {"record", {"--record", {"simulate"}, {}, true}},
  };
  std::string label = s.command, name;
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (k == "command") continue;
      if (k == "name") {
        if (!v.is_string() || v.get<std::string>().empty()) fail(file, where + "/name", "expected a non-empty string");
        name = v.get<std::string>();
        continue;
      }
      const auto it = options.find(k);
      if (it == options.end()) fail(file, where + "/" + k, "unknown stage option");
      const Opt& o = it->second;
      if (!o.commands.count(s.command)) fail(file, where + "/" + k, "`" + s.command + "` takes no " + k);
      if (o.flag_only) {
        if (!v.is_boolean()) fail(file, where + "/" + k, "expected true or false");
        if (v.get<bool>()) s.args.push_back(o.flag);
        continue;
      }
      std::string value;
      if (v.is_string()) value = v.get<std::string>();
      else if (v.is_number_integer()) value = std::to_string(v.get<long long>());
      else fail(file, where + "/" + k, "expected a string or a whole number");
      if (!o.values.empty() && !o.values.count(value)) fail(file, where + "/" + k, "'" + value + "' is not allowed");
      s.args.push_back(o.flag);
      s.args.push_back(value);
      if (k == "protocol" || k == "load" || k == "preset") label += ":" + value;
    }
  }
  s.name = name.empty() ? label : name;
  return s;
}

}  // namespace

Sweep parse_sweep(const std::string& text, const std::string& path) {
  parse_json(text, path);  // malformed, too deep, out of range: one-line InvalidInput
  const Json j = Json::parse(text);  // key order kept: the grid's order is the file's
  if (!j.is_object()) fail(path, "/", "expected an object");
  only(j, {"name", "description", "scenes", "stages", "parameters", "samples", "seed", "seed_key", "job_timeout_s", "keep_outputs"}, path, "");
  Sweep s;
  s.path = path;
  s.name = std::filesystem::path(path).stem().string();
  if (j.contains("name")) {
    if (!j["name"].is_string() || j["name"].get<std::string>().empty()) fail(path, "/name", "expected a non-empty string");
    s.name = j["name"].get<std::string>();
  }
  if (j.contains("seed")) {
    if (!j["seed"].is_number_unsigned()) fail(path, "/seed", "expected a whole number ≥ 0");
    s.seed = j["seed"].get<std::uint64_t>();
  }
  if (j.contains("seed_key")) {
    if (!j["seed_key"].is_string() || j["seed_key"].get<std::string>().empty()) fail(path, "/seed_key", "expected a scene key path");
    s.seed_key = j["seed_key"].get<std::string>();
  }
  if (j.contains("job_timeout_s")) {
    s.job_timeout_s = finite(j["job_timeout_s"], path, "/job_timeout_s");
    if (!(s.job_timeout_s > 0)) fail(path, "/job_timeout_s", "expected > 0 seconds");
  }
  if (j.contains("keep_outputs")) {
    if (!j["keep_outputs"].is_boolean()) fail(path, "/keep_outputs", "expected true or false");
    s.keep_outputs = j["keep_outputs"].get<bool>();
  }
  // scenes
  if (!j.contains("scenes") || !j["scenes"].is_array() || j["scenes"].empty()) fail(path, "/scenes", "expected a non-empty list of scene files");
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  for (std::size_t i = 0; i < j["scenes"].size(); ++i) {
    const Json& e = j["scenes"][i];
    const std::string where = "/scenes/" + std::to_string(i);
    SceneEntry se;
    if (e.is_string()) {
      se.file = e.get<std::string>();
    } else if (e.is_object()) {
      only(e, {"file", "name", "set", "reference"}, path, where);
      if (!e.contains("file") || !e["file"].is_string()) fail(path, where + "/file", "missing");
      se.file = e["file"].get<std::string>();
      if (e.contains("name")) {
        if (!e["name"].is_string() || e["name"].get<std::string>().empty()) fail(path, where + "/name", "expected a non-empty string");
        se.label = e["name"].get<std::string>();
      }
      if (e.contains("set")) {
        if (!e["set"].is_object()) fail(path, where + "/set", "expected {key path: value}");
        for (const auto& [k, v] : e["set"].items()) se.sets.push_back(k + "=" + (v.is_string() ? v.get<std::string>() : v.dump()));
      }
      if (e.contains("reference")) {
        if (!e["reference"].is_object()) fail(path, where + "/reference", "expected {report key: number or true/false}");
        for (const auto& [k, v] : e["reference"].items())
          if (!v.is_boolean()) finite(v, path, where + "/reference/" + k);
        se.reference = e["reference"];
      }
    } else {
      fail(path, where, "expected a file name or {\"file\": ..., \"reference\": {...}}");
    }
    if (se.file.empty()) fail(path, where, "empty file name");
    if (se.label.empty()) se.label = std::filesystem::path(se.file).stem().string();
    for (const auto& other : s.scenes)
      if (other.label == se.label) fail(path, where, "a second scene named '" + se.label + "' (give each entry a distinct \"name\")");
    se.path = std::filesystem::path(se.file).is_absolute() ? std::filesystem::path(se.file) : base / se.file;
    try {
      check_input_file(se.path.string(), "scene file", kMaxJsonFileBytes, path + ": " + where);
    } catch (const IoError& err) {  // a sweep's scene that cannot be read is bad sweep input
      throw InvalidInput(err.what());
    }
    s.scenes.push_back(std::move(se));
  }
  // stages
  if (!j.contains("stages") || !j["stages"].is_array() || j["stages"].empty())
    fail(path, "/stages", "expected a non-empty list (e.g. [\"verify\", {\"command\": \"simulate\", \"protocol\": \"tilt\"}])");
  std::set<std::string> names;
  for (std::size_t i = 0; i < j["stages"].size(); ++i) {
    Stage st = parse_stage(j["stages"][i], path, "/stages/" + std::to_string(i));
    if (!names.insert(st.name).second) fail(path, "/stages/" + std::to_string(i), "two stages named '" + st.name + "' (give a name)");
    s.stages.push_back(std::move(st));
  }
  // grid
  std::vector<std::vector<Json>> values;
  double grid_size = 1;
  if (j.contains("parameters")) {
    if (!j["parameters"].is_object()) fail(path, "/parameters", "expected {key path: values}");
    for (const auto& [k, v] : j["parameters"].items()) {
      if (k.empty() || k.find('=') != std::string::npos) fail(path, "/parameters/" + k, "expected a key path such as simulation.friction");
      s.grid_keys.push_back(k);
      values.push_back(grid_values(v, s.seed, path, "/parameters/" + k));
      grid_size *= static_cast<double>(values.back().size());
      if (grid_size > kMaxJobs) fail(path, "/parameters/" + k, "the grid grows beyond " + std::to_string(kMaxJobs) + " points here");
    }
  }
  // joint samples
  std::vector<Json> samples(1, Json::object());
  if (j.contains("samples")) {
    const Json& sj = j["samples"];
    if (!sj.is_object()) fail(path, "/samples", "expected {count, parameters}");
    only(sj, {"count", "parameters"}, path, "/samples");
    if (!sj.contains("count") || !sj["count"].is_number_integer() || sj["count"].get<long long>() <= 0)
      fail(path, "/samples/count", "expected a whole number > 0");
    const long long n = sj["count"].get<long long>();
    if (n > kMaxJobs) fail(path, "/samples/count", "more than " + std::to_string(kMaxJobs));
    if (!sj.contains("parameters") || !sj["parameters"].is_object() || sj["parameters"].empty())
      fail(path, "/samples/parameters", "expected {key path: {uniform|normal|choice}}");
    for (const auto& [k, d] : sj["parameters"].items()) {
      const std::string where = "/samples/parameters/" + k;
      if (!d.is_object()) fail(path, where, "expected {uniform|normal|choice: ...}");
      check_distribution(d, path, where, false);
      if (std::find(s.grid_keys.begin(), s.grid_keys.end(), k) != s.grid_keys.end()) fail(path, where, "also a grid parameter");
      s.sample_keys.push_back(k);
    }
    samples.assign(static_cast<std::size_t>(n), Json::object());
    Draws r{splitmix64(s.seed ^ 0x5a3c9e1bULL)};
    for (auto& smp : samples)
      for (const auto& k : s.sample_keys) smp[k] = draw(sj["parameters"][k], r, path, "/samples/parameters/" + k);
  }
  double count = static_cast<double>(s.scenes.size() * s.stages.size() * samples.size());
  for (const auto& v : values) count *= static_cast<double>(v.size());
  if (count > kMaxJobs) fail(path, "/parameters", "the sweep expands to more than " + std::to_string(kMaxJobs) + " jobs");
  // expansion: scene, stage, grid (odometer, last key fastest), sample
  std::size_t grid = 1;
  for (const auto& v : values) grid *= v.size();
  for (int sc = 0; sc < static_cast<int>(s.scenes.size()); ++sc)
    for (int st = 0; st < static_cast<int>(s.stages.size()); ++st)
      for (std::size_t g = 0; g < grid; ++g)
        for (const Json& smp : samples) {
          Job job;
          job.id = static_cast<int>(s.jobs.size());
          job.scene = sc, job.stage = st;
          std::size_t rest = g;
          std::vector<Json> pick(values.size());
          for (std::size_t k = values.size(); k-- > 0;) pick[k] = values[k][rest % values[k].size()], rest /= values[k].size();
          for (std::size_t k = 0; k < values.size(); ++k) job.params[s.grid_keys[k]] = pick[k];
          for (const auto& [k, v] : smp.items()) job.params[k] = v;
          job.seed = splitmix64(s.seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(job.id));
          job.sets = s.scenes[static_cast<std::size_t>(sc)].sets;
          for (const auto& [k, v] : job.params.items()) job.sets.push_back(k + "=" + (v.is_string() ? v.get<std::string>() : v.dump()));
          if (!s.seed_key.empty()) job.sets.push_back(s.seed_key + "=" + std::to_string(job.seed >> 11));  // < 2^53: exact in JSON readers
          s.jobs.push_back(std::move(job));
        }
  Json plan = Json::array();
  for (const auto& sc : s.scenes) plan.push_back(Json{sc.label, sc.path.string(), sc.sets});
  for (const auto& st : s.stages) plan.push_back(Json{st.name, st.command, st.args});
  for (const auto& jb : s.jobs) plan.push_back(Json{jb.id, jb.scene, jb.stage, jb.sets});
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(plan.dump())));
  s.digest = hex;
  return s;
}

void validate_keys(const Sweep& s) {
  std::vector<std::string> keys = s.grid_keys;
  keys.insert(keys.end(), s.sample_keys.begin(), s.sample_keys.end());
  if (!s.seed_key.empty()) keys.push_back(s.seed_key);
  for (std::size_t sc = 0; sc < s.scenes.size(); ++sc) {
    const std::string scene = s.scenes[sc].path.string();
    const std::string raw = read_input_file(scene, "scene file", kMaxJsonFileBytes, s.path + ": /scenes/" + std::to_string(sc));
    std::vector<std::string> entry_keys;
    for (const auto& set : s.scenes[sc].sets) entry_keys.push_back(set.substr(0, set.find('=')));
    std::vector<std::string> all = entry_keys;
    all.insert(all.end(), keys.begin(), keys.end());
    for (std::size_t ki = 0; ki < all.size(); ++ki) {
      const std::string& key = all[ki];
      const bool fixed = ki < entry_keys.size();
      const bool seed = key == s.seed_key && std::find(s.grid_keys.begin(), s.grid_keys.end(), key) == s.grid_keys.end() &&
                        std::find(s.sample_keys.begin(), s.sample_keys.end(), key) == s.sample_keys.end();
      const std::string where = fixed ? "/scenes/" + std::to_string(sc) + "/set/" + key : seed ? "/seed_key" : (std::find(s.grid_keys.begin(), s.grid_keys.end(), key) != s.grid_keys.end()
                                                          ? "/parameters/" + key
                                                          : "/samples/parameters/" + key);
      std::string jpath;  // simulation.friction → /simulation/friction
      for (char c : key) jpath += c == '.' ? '/' : c;
      jpath = "/" + jpath;
      // the values this key takes in the jobs of this scene, first one that parses decides
      std::vector<std::string> sets;
      if (fixed) sets.push_back(s.scenes[sc].sets[ki]);
      for (const auto& jb : s.jobs) {
        if (fixed) break;
        if (jb.scene != static_cast<int>(sc)) continue;
        for (const auto& st : jb.sets)
          if (st.compare(0, key.size() + 1, key + "=") == 0) sets.push_back(st);
        if (sets.size() >= 8) break;
      }
      bool parsed = false;
      for (const auto& set : sets) {
        std::vector<std::string> warnings;
        try {
          std::vector<std::string> applied = s.scenes[sc].sets;
          applied.push_back(set);
          const std::string text = gen::apply_overrides(raw, applied, scene);
          if (parse_json(text, scene).contains("assembly")) {
            warnings = sim::parse_assembly_scene(text, scene).warnings;
          } else {
            warnings = gen::parse_scene(text, scene).warnings;
            sim::parse_simulation(text, scene, &warnings);
          }
        } catch (const InvalidInput&) {
          continue;  // a bad value: that job fails and is recorded
        }
        parsed = true;
        for (const auto& w : warnings) {
          const auto colon = w.find(": unknown key");
          if (colon == std::string::npos) continue;
          const std::string p = w.substr(0, colon);
          if (jpath == p || jpath.compare(0, p.size() + 1, p + "/") == 0)
            fail(s.path, where, "unknown key path in " + s.scenes[sc].file + " (the scene reader says '" + w + "')");
        }
        break;
      }
      (void)parsed;
    }
  }
}

Sweep load_sweep(const std::string& path) {
  Sweep s = parse_sweep(read_input_file(path, "sweep file", kMaxJsonFileBytes), path);
  validate_keys(s);
  return s;
}

}  // namespace masonry::sweep
