// masonry sweep SWEEP.json --out DIR [-j N] [--resume]: scenes × parameters × stages as jobs, each a
// `masonry` child process; under `mpirun -np K` the jobs are spread over the ranks (sweep/sweep.h).
#include <iostream>
#include <streambuf>

#include "cli/commands.h"
#include "sweep/mpi_comm.h"
#include "sweep/sweep.h"

namespace masonry::cli {
namespace {

struct SweepArgs {
  std::string sweep, out;
  int jobs = 0;
  bool resume = false, quiet = false;
};

int run_sweep_command(const SweepArgs& a) {
  const sweep::Sweep s = sweep::load_sweep(a.sweep);
  sweep::RunOptions o;
  o.slots = a.jobs;
  o.resume = a.resume;
  o.quiet = a.quiet || sweep::mpi::rank() != 0;
  const sweep::RunStats st = sweep::run_sweep(s, a.out, o);
  if (sweep::mpi::rank() == 0 && !a.quiet)
    std::cerr << "sweep: " << st.run << " jobs run (" << st.ok << " ok, " << st.failed << " failed, " << st.timeout << " timed out), "
              << st.skipped << " skipped; " << a.out << "/summary.md\n";
  return kExitOk;
}

// A stream buffer that drops everything: ranks other than 0 stay silent (rank 0 reports).
struct NullBuf : std::streambuf {
  int overflow(int c) override { return c; }
};

}  // namespace

CLI::App* add_sweep_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run a sweep (scenes × parameters × stages) locally or under mpirun; results.jsonl, summaries, plots");
  cmd->add_option("sweep", args->sweep, "Sweep file (JSON, README \"Sweeps\")")->required();
  cmd->add_option("--out", args->out, "Output folder: results.jsonl (one line per job), summary.csv/.md, plots")->required();
  cmd->add_option("-j,--jobs", args->jobs, "Concurrent jobs per process (default: hardware threads; 1 per rank under mpirun)")
      ->check(CLI::Range(1, 4096));
  cmd->add_flag("--resume", args->resume, "Finish an interrupted sweep in --out: jobs already in results.jsonl are skipped");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] {
    if (sweep::mpi_launched()) {
      if (!sweep::built_with_mpi()) {
        std::cerr << "error: sweep: started by mpirun/srun, but this masonry was built without MPI "
                     "(install libopenmpi-dev: scripts/setup.sh, then reconfigure), or run it without mpirun\n";
        exit_code = kExitUsage;
        return;
      }
      sweep::mpi::init();
    }
    static NullBuf null;
    std::streambuf* saved = std::cerr.rdbuf();
    if (sweep::mpi::rank() != 0) std::cerr.rdbuf(&null);
    exit_code = guarded([&] { return run_sweep_command(*args); });
    std::cerr.rdbuf(saved);
    sweep::mpi::finalize();
  });
  return cmd;
}

}  // namespace masonry::cli
