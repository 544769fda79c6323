#pragma once
// Sweeps (issue 16): scenes × parameters × stages, expanded into jobs. Each job is one `masonry`
// child process, a pure function of (scene, --set overrides, seed); N local slots run them, and
// under `mpirun` every rank does (rank 0 assigns jobs one at a time and writes every result).
//
// Sweep file (JSON; paths relative to it; README "Sweeps"):
//   {"name": "arch-fragility",
//    "scenes": ["../scenes/arch.json", {"file": "b.json", "name": "b-thin", "set": {"assembly.arch.thickness": 0.12},
//                                       "reference": {"critical_tilt_factor": 0.149, "stable": true}}],
//    "stages": ["verify", {"command": "simulate", "protocol": "tilt", "preset": "reference", "name": "tilt-ref"}],
//    "parameters": {"assembly.arch.thickness": [0.10, 0.11],               // a list
//                   "simulation.friction": {"from": 0.6, "to": 0.9, "step": 0.1},   // a range (or "count")
//                   "material.density": {"uniform": [1800, 2600], "samples": 3}},  // seeded draws
//    "samples": {"count": 5, "parameters": {"simulation.friction": {"uniform": [0.6, 0.9]}}},
//    "seed": 1, "seed_key": "verify.gap_seed", "job_timeout_s": 600, "keep_outputs": false}
// The grid is the product of `parameters` (last key fastest); each `samples` draw is a joint
// sample, crossed with the grid. Jobs are numbered scene-major, then stage, grid, sample.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace masonry::sweep {

using Json = nlohmann::ordered_json;

/// One protocol a job runs: a `masonry` subcommand and its options.
struct Stage {
  std::string name;               ///< label in results (default: command[:protocol|load][:preset])
  std::string command;            ///< form | fit | blocks | verify | run | simulate
  std::vector<std::string> args;  ///< CLI options from the stage's keys (--protocol tilt, --load point, ...)
};

struct SceneEntry {
  std::string label;           ///< "name" in the sweep file, else the file's stem; unique; results' "scene"
  std::string file;            ///< as written in the sweep file
  std::filesystem::path path;  ///< resolved against the sweep file's folder
  Json reference = Json::object();  ///< report key → reference number or verdict (error columns, Pareto table)
  std::vector<std::string> sets;    ///< fixed overrides of this entry ("set": {key: value}), before the job's
};

struct Job {
  int id = 0, scene = 0, stage = 0;
  Json params = Json::object();   ///< key path → value, grid keys then sample keys
  std::uint64_t seed = 0;         ///< splitmix64 of the sweep seed and the job id
  std::vector<std::string> sets;  ///< the `--set` arguments (the scene entry's, params, then seed_key=seed)
};

struct Sweep {
  std::string path, name;
  std::vector<SceneEntry> scenes;
  std::vector<Stage> stages;
  std::vector<std::string> grid_keys, sample_keys;
  std::vector<Job> jobs;
  double job_timeout_s = 3600;
  std::string seed_key;  ///< when set, every job gets --set seed_key=<job seed>
  std::uint64_t seed = 1;
  bool keep_outputs = false;  ///< keep each job's output folder under DIR/jobs/<id>
  std::string digest;         ///< FNV-1a of the expanded plan: --resume refuses another sweep's folder
};

/// Parses and expands a sweep file. Throws InvalidInput naming the file and JSON path: unknown
/// keys, empty lists or ranges, sample counts ≤ 0, a stage option its command does not take,
/// an unreadable scene. Does not check the key paths against the scenes (validate_keys does).
Sweep parse_sweep(const std::string& text, const std::string& path);

/// Every parameter key must be a key the scene reads: each scene is parsed with the key set to
/// its first value that parses, and a scene-parser warning "unknown key" on the key's path (or a
/// prefix of it) is an InvalidInput "<sweep>: /parameters/<key>: unknown key path in <scene> …".
/// A value that fails to parse is not an error here: that job fails and is recorded.
void validate_keys(const Sweep& s);

/// parse_sweep(file) + validate_keys.
Sweep load_sweep(const std::string& path);

/// 64-bit mix used for job seeds and sample draws (public so that tests can check seeds).
std::uint64_t splitmix64(std::uint64_t x);

struct RunOptions {
  int slots = 0;          ///< concurrent jobs per process (0: hardware threads without MPI, 1 per rank with it)
  bool resume = false;    ///< skip job ids already in DIR/results.jsonl (the sweep must be the same)
  bool quiet = false;     ///< no progress on stderr
  std::filesystem::path masonry;  ///< the executable that runs each job (default: this very binary, /proc/self/exe)
};

struct RunStats {
  int jobs = 0, skipped = 0, run = 0, ok = 0, failed = 0, timeout = 0;
  int ranks = 1, slots = 1;
  double wall_s = 0;
};

/// Runs the jobs of `s` not yet in OUT/results.jsonl, appending one line per job as it finishes,
/// then writes summary.csv, summary.md, run.json and the plots. Throws InvalidInput when OUT holds
/// another sweep's results, or results without --resume. Under MPI (see mpi_launched) call it on
/// every rank; only rank 0 writes.
RunStats run_sweep(const Sweep& s, const std::filesystem::path& out, const RunOptions& o);

/// True when the process was started by mpirun/srun with more than one rank (environment).
bool mpi_launched();
/// True when this build has MPI (Debian libopenmpi-dev found at configure time).
bool built_with_mpi();

/// Reads results.jsonl; an incomplete last line (no newline: a killed run) is dropped and, with
/// `repair`, cut from the file. \throws InvalidInput "<file>:<line>: not a sweep results line"
/// for a complete line that is not one (wrong JSON or missing/mistyped keys).
std::vector<Json> read_results(const std::filesystem::path& file, bool repair);

/// Did the job's structure fail? formwork/run: !stable; verify: !static_equilibrium (target
/// scenes: or the contact model collapses). Empty when the report carries no verdict.
std::optional<bool> collapsed(const Json& report);

/// Writes summary.csv, summary.md and the SVG plots (fragility per grid axis, load-factor
/// distributions, wall time against error when scenes carry references) into `out`.
void write_summaries(const Sweep& s, const std::vector<Json>& results, const Json& run_info,
                     const std::filesystem::path& out);

}  // namespace masonry::sweep
