// Running a sweep (sweep.h): child processes in N slots, job sources (local queue, MPI
// coordinator on rank 0, MPI worker on the other ranks), results.jsonl, resume.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "generator/core/errors.h"
#include "sweep/mpi_comm.h"
#include "sweep/sweep.h"

extern char** environ;

namespace masonry::sweep {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

bool mpi_launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"}) {
    const char* s = std::getenv(v);
    if (s && std::atoi(s) > 1) return true;
  }
  return false;
}

bool built_with_mpi() {
#ifdef MASONRY_HAVE_MPI
  return true;
#else
  return false;
#endif
}

std::vector<Json> read_results(const fs::path& file, bool repair) {
  std::vector<Json> out;
  std::ifstream in(file, std::ios::binary);
  if (!in) return out;
  std::string line;
  std::uintmax_t good = 0;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (in.eof()) break;  // no newline: cut by a kill mid-write (lines are written whole, newline last)
    const Json j = Json::parse(line, nullptr, false);
    const bool valid = j.is_object() && j.contains("job") && j["job"].is_number_integer() && j.contains("scene") &&
                       j["scene"].is_string() && j.contains("stage") && j["stage"].is_string() && j.contains("status") &&
                       j["status"].is_string() && j.contains("params") && j["params"].is_object() && j.contains("report") &&
                       (j["report"].is_object() || j["report"].is_null()) && j.contains("wall_s") && j["wall_s"].is_number() &&
                       j.contains("cpu_s") && j["cpu_s"].is_number() && j.contains("error") && j["error"].is_string();
    if (!valid)
      throw InvalidInput(file.string() + ":" + std::to_string(number) + ": not a sweep results line (edited by hand? remove it, --resume reruns that job)");
    out.push_back(j);
    good += line.size() + 1;
  }
  in.close();
  if (repair && fs::exists(file) && fs::file_size(file) != good) fs::resize_file(file, good);
  return out;
}

namespace {

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

std::string hostname() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  if (last.size() > 400) last = last.substr(0, 400) + "…";
  return last;
}

struct Running {
  const Job* job = nullptr;
  pid_t pid = -1;
  Clock::time_point start;
  fs::path work;
};

// Where jobs come from and where their lines go.
class JobSource {
 public:
  virtual ~JobSource() = default;
  virtual std::optional<int> next() = 0;          ///< a job id to run now, none if none (now or ever)
  virtual void done(const std::string& line) = 0;  ///< a finished job's results line
  virtual void poll() {}                           ///< serve others (MPI rank 0)
  virtual bool exhausted() const = 0;              ///< no job will ever come again
};

// Rank 0: the queue of jobs still to run and the results file.
class Coordinator : public JobSource {
 public:
  Coordinator(std::deque<int> queue, const fs::path& results, int total, int already, bool quiet)
      : queue_(std::move(queue)), total_(total), done_count_(already), quiet_(quiet), start_(Clock::now()) {
    fd_ = ::open(results.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError(results.string() + ": cannot open for appending: " + std::strerror(errno));
    remote_ = mpi::size() - 1;
  }
  ~Coordinator() override { ::close(fd_); }
  std::optional<int> next() override {
    if (queue_.empty()) return std::nullopt;
    const int id = queue_.front();
    queue_.pop_front();
    return id;
  }
  void done(const std::string& line) override {
    const std::string l = line + "\n";
    std::size_t off = 0;
    while (off < l.size()) {
      const ssize_t w = ::write(fd_, l.data() + off, l.size() - off);
      if (w < 0) {
        if (errno == EINTR) continue;
        throw IoError("results.jsonl: write failed: " + std::string(std::strerror(errno)));
      }
      off += static_cast<std::size_t>(w);
    }
    ::fdatasync(fd_);
    ++done_count_, ++run_;
    const Json j = Json::parse(line, nullptr, false);
    const std::string status = j.is_object() ? j.value("status", "") : "";
    if (status == "ok") ++ok_;
    else if (status == "timeout") ++timeout_;
    else ++failed_;
    progress(false);
  }
  void poll() override {
    mpi::Message m;
    while (mpi::poll(m)) {
      if (m.tag == mpi::kResult) {
        done(m.body);
      } else if (m.tag == mpi::kRequest) {
        const auto id = next();
        mpi::send_job(m.source, id ? *id : -1);
      } else if (m.tag == mpi::kFinished) {
        --remote_;
      }
    }
  }
  bool exhausted() const override { return queue_.empty() && remote_ == 0; }
  void progress(bool final) {
    if (quiet_) return;
    const double t = std::chrono::duration<double>(Clock::now() - start_).count();
    if (final ? printed_last_ : t - last_print_ < 0.5 && done_count_ < total_) return;
    printed_last_ = done_count_ == total_;
    last_print_ = t;
    const double rate = t > 0 ? run_ / t : 0;
    std::ostringstream s;
    s.precision(3);
    s << "sweep: " << done_count_ << "/" << total_ << " jobs (" << ok_ << " ok, " << failed_ << " failed, " << timeout_
      << " timed out) in " << t << " s, " << rate << " jobs/s";
    if (rate > 0 && done_count_ < total_) s << ", ETA " << (total_ - done_count_) / rate << " s";
    std::cerr << s.str() << "\n";
  }
  int run_ = 0, ok_ = 0, failed_ = 0, timeout_ = 0;

 private:
  std::deque<int> queue_;
  int fd_ = -1, remote_ = 0, total_ = 0, done_count_ = 0;
  bool quiet_ = false;
  Clock::time_point start_;
  double last_print_ = -1;
  bool printed_last_ = false;
};

// Ranks > 0: ask rank 0 for each job, send each line back.
class Worker : public JobSource {
 public:
  std::optional<int> next() override {
    if (stopped_) return std::nullopt;
    const int id = mpi::request_job();
    if (id < 0) {
      stopped_ = true;
      return std::nullopt;
    }
    return id;
  }
  void done(const std::string& line) override { mpi::send_result(line); }
  bool exhausted() const override { return stopped_; }

 private:
  bool stopped_ = false;
};

struct Runner {
  const Sweep& s;
  fs::path out, exe;  ///< exe empty: /proc/self/exe
  fs::path shown;     ///< argv[0] of the jobs
  std::string host;

  Running start(const Job& job) const {
    Running r;
    r.job = &job;
    r.work = out / ".work" / (std::to_string(::getpid()) + "-" + std::to_string(job.id));
    fs::remove_all(r.work);
    fs::create_directories(r.work);
    const Stage& st = s.stages[static_cast<std::size_t>(job.stage)];
    std::vector<std::string> args = {exe.empty() ? shown.string() : exe.string(), st.command, s.scenes[static_cast<std::size_t>(job.scene)].path.string(),
                                     "--out", (r.work / "out").string(), "-q"};
    args.insert(args.end(), st.args.begin(), st.args.end());
    for (const auto& set : job.sets) args.push_back("--set"), args.push_back(set);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, (r.work / "log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawnattr_t at;
    posix_spawnattr_init(&at);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);  // own group: a timeout kills all of it
    posix_spawnattr_setpgroup(&at, 0);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&at, &none);
    r.start = Clock::now();
    // the running binary itself (its inode, even if a rebuild replaced the file meanwhile), unless given
    const std::string program = exe.empty() ? std::string("/proc/self/exe") : exe.string();
    const int rc = posix_spawn(&r.pid, program.c_str(), &fa, &at, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    if (rc != 0) throw IoError(program + ": cannot start a job: " + std::strerror(rc));
    return r;
  }

  std::string finish(const Running& r, int status, const rusage& ru, bool timed_out) const {
    const Job& job = *r.job;
    Json line;
    line["job"] = job.id;
    line["scene"] = s.scenes[static_cast<std::size_t>(job.scene)].label;
    line["stage"] = s.stages[static_cast<std::size_t>(job.stage)].name;
    line["params"] = job.params;
    line["seed"] = job.seed;
    Json report = nullptr;
    const fs::path rep = r.work / "out" / "report.json";
    if (fs::exists(rep)) {
      std::ifstream in(rep);
      std::stringstream ss;
      ss << in.rdbuf();
      report = Json::parse(ss.str(), nullptr, false);
      if (report.is_discarded()) report = nullptr;
    }
    std::string state = "failed", error;
    Json code = nullptr;
    if (timed_out) {
      state = "timeout";
      error = "killed after job_timeout_s = " + Json(s.job_timeout_s).dump() + " s";
    } else if (WIFSIGNALED(status)) {
      error = "killed by signal " + std::to_string(WTERMSIG(status)) + "; " + last_line(r.work / "log.txt");
    } else {
      const int c = WEXITSTATUS(status);
      code = c;
      // 0, and 6/7 (not self-supporting, collapsed) with a report: outcomes, not failures
      if ((c == kExitOk || c == kExitStrict || c == kExitCollapsed) && report.is_object()) state = "ok";
      else error = c == kExitOk ? "no report.json" : last_line(r.work / "log.txt");
    }
    line["status"] = state;
    line["exit_code"] = code;
    line["error"] = error;
    line["report"] = report;
    line["wall_s"] = std::chrono::duration<double>(Clock::now() - r.start).count();
    line["cpu_s"] = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                    1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    line["host"] = host;
    line["rank"] = mpi::size() > 1 ? mpi::rank() : 0;
    std::error_code ec;
    if (s.keep_outputs && fs::exists(r.work / "out")) {
      const fs::path dst = out / "jobs" / std::to_string(job.id);
      fs::create_directories(dst.parent_path());
      fs::remove_all(dst, ec);
      fs::rename(r.work / "out", dst, ec);
      fs::rename(r.work / "log.txt", out / "jobs" / (std::to_string(job.id) + ".log"), ec);
    }
    fs::remove_all(r.work, ec);
    return line.dump();
  }

  void kill_all(std::vector<Running>& running) const {
    for (auto& r : running) {
      ::kill(-r.pid, SIGKILL);
      int st = 0;
      ::waitpid(r.pid, &st, 0);
      std::error_code ec;
      fs::remove_all(r.work, ec);
    }
    running.clear();
  }

  void loop(JobSource& src, int slots) const {
    std::vector<Running> running;
    try {
      loop(src, slots, running);
    } catch (...) {
      kill_all(running);  // no orphaned jobs
      throw;
    }
  }

  void loop(JobSource& src, int slots, std::vector<Running>& running) const {
    while (true) {
      if (g_signal) {
        kill_all(running);
        throw IoError("sweep interrupted by signal " + std::to_string(g_signal.load()) +
                      "; finished jobs are in results.jsonl, --resume runs the rest");
      }
      while (static_cast<int>(running.size()) < slots) {
        const auto id = src.next();
        if (!id) break;
        running.push_back(start(s.jobs.at(static_cast<std::size_t>(*id))));
      }
      if (running.empty() && src.exhausted()) break;
      for (auto it = running.begin(); it != running.end();) {
        int status = 0;
        rusage ru{};
        pid_t w = ::wait4(it->pid, &status, WNOHANG, &ru);
        bool timed_out = false;
        if (w == 0) {
          if (std::chrono::duration<double>(Clock::now() - it->start).count() <= s.job_timeout_s) {
            ++it;
            continue;
          }
          ::kill(-it->pid, SIGKILL);
          w = ::wait4(it->pid, &status, 0, &ru);
          timed_out = true;
        }
        if (w < 0 && errno == EINTR) {
          ++it;
          continue;
        }
        src.done(finish(*it, status, ru, timed_out));
        it = running.erase(it);
      }
      src.poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(3));
    }
  }
};

}  // namespace

RunStats run_sweep(const Sweep& s, const fs::path& out, const RunOptions& o) {
  const bool multi = mpi::size() > 1;
  const bool root = mpi::rank() == 0;
  RunStats stats;
  stats.jobs = static_cast<int>(s.jobs.size());
  stats.ranks = mpi::size();
  stats.slots = o.slots > 0 ? o.slots : multi ? 1 : std::max(1u, std::thread::hardware_concurrency());
  const fs::path results = out / "results.jsonl";
  std::deque<int> queue;
  std::exception_ptr refusal;
  if (root) {
    try {
      if (fs::exists(out) && !fs::is_directory(out)) throw InvalidInput(out.string() + ": --out: exists and is not a folder");
      const fs::path plan = out / "plan.json";
      if (fs::exists(results) || fs::exists(plan)) {
        if (!o.resume)
          throw InvalidInput(out.string() + ": --out: holds a sweep's results (results.jsonl); add --resume to finish it, or choose another folder");
        std::ifstream in(plan);
        std::stringstream ss;
        ss << in.rdbuf();
        const Json p = Json::parse(ss.str(), nullptr, false);
        if (!p.is_object() || p.value("digest", "") != s.digest)
          throw InvalidInput(out.string() + ": --resume: the folder was made by another sweep (plan digest " +
                             (p.is_object() ? p.value("digest", "?") : std::string("?")) + ", this sweep " + s.digest + ")");
      } else if (fs::exists(out) && !fs::is_empty(out)) {
        throw InvalidInput(out.string() + ": --out: a non-empty folder that holds no sweep");
      }
      fs::create_directories(out);
      std::set<int> finished;
      for (const auto& j : read_results(results, true)) finished.insert(j["job"].get<int>());
      for (const auto& j : s.jobs)
        if (!finished.count(j.id)) queue.push_back(j.id);
      stats.skipped = static_cast<int>(finished.size());
      Json plan_json;
      plan_json["sweep"] = s.path;
      plan_json["name"] = s.name;
      plan_json["digest"] = s.digest;
      plan_json["jobs"] = Json::array();
      for (const auto& j : s.jobs)
        plan_json["jobs"].push_back({{"job", j.id}, {"scene", s.scenes[static_cast<std::size_t>(j.scene)].label},
                                     {"stage", s.stages[static_cast<std::size_t>(j.stage)].name}, {"params", j.params}, {"seed", j.seed}});
      std::ofstream(plan) << plan_json.dump(1) << "\n";
    } catch (...) {
      refusal = std::current_exception();
    }
  }
  if (mpi::broadcast(refusal ? 0 : 1) == 0) {
    if (root) std::rethrow_exception(refusal);
    throw InvalidInput("rank 0 refused the sweep");
  }
  if (!root) fs::create_directories(out / ".work");  // a node without the shared folder
  std::error_code link_error;
  Runner runner{s, out, o.masonry, fs::read_symlink("/proc/self/exe", link_error), hostname()};
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  const auto t0 = Clock::now();
  if (root) {
    if (!o.quiet)
      std::cerr << "sweep " << s.name << ": " << s.jobs.size() << " jobs (" << stats.skipped << " already done), " << stats.ranks
                << " rank(s) × " << stats.slots << " slot(s)\n";
    Coordinator c(std::move(queue), results, stats.jobs, stats.skipped, o.quiet);
    runner.loop(c, stats.slots);
    c.progress(true);
    stats.run = c.run_, stats.ok = c.ok_, stats.failed = c.failed_, stats.timeout = c.timeout_;
  } else {
    Worker w;
    runner.loop(w, stats.slots);
    mpi::send_finished();
  }
  stats.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  std::error_code ec;
  fs::remove(out / ".work", ec);  // only when empty
  if (root) {
    Json info;
    info["sweep"] = s.path;
    info["jobs"] = stats.jobs;
    info["skipped"] = stats.skipped;
    info["run"] = stats.run;
    info["ok"] = stats.ok;
    info["failed"] = stats.failed;
    info["timeout"] = stats.timeout;
    info["ranks"] = stats.ranks;
    info["slots_per_rank"] = stats.slots;
    info["wall_s"] = stats.wall_s;
    info["jobs_per_s"] = stats.wall_s > 0 ? stats.run / stats.wall_s : 0.0;
    info["mpi"] = multi;
    std::ofstream(out / "run.json") << info.dump(2) << "\n";
    write_summaries(s, read_results(results, false), info, out);
  }
  return stats;
}

}  // namespace masonry::sweep
