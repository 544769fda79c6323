#include "generator/io/targets.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <muParser.h>

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <assimp/Importer.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <vector>

#include "generator/core/errors.h"
#include "generator/core/input_file.h"

namespace masonry::gen {
namespace {

namespace fs = std::filesystem;

class ExpressionField final : public HeightField {
 public:
  explicit ExpressionField(const std::string& expr) {
    try {
      parser_.DefineVar("x", &x_);
      parser_.DefineVar("y", &y_);
      parser_.DefineConst("pi", M_PI);
      parser_.SetExpr(expr);
      const auto used = parser_.GetUsedVar();
      for (const auto& [name, ptr] : used)
        if (name != "x" && name != "y") throw InvalidInput("unknown variable '" + name + "' (only x and y)");
      (void)parser_.Eval();
    } catch (const mu::Parser::exception_type& e) {
      throw InvalidInput("expression '" + expr + "': " + e.GetMsg());
    }
  }
  double height(double x, double y) const override {
    x_ = x;
    y_ = y;
    try {
      return parser_.Eval();
    } catch (const mu::Parser::exception_type& e) {
      throw InvalidInput("expression evaluation failed: " + e.GetMsg());
    }
  }

 private:
  mutable double x_ = 0.0, y_ = 0.0;
  mutable mu::Parser parser_;
};

}  // namespace

std::shared_ptr<HeightField> make_expression_field(const std::string& expression) {
  return std::make_shared<ExpressionField>(expression);
}

namespace {

// What assimp read: raw vertex coordinates and triangles (points and lines dropped), or its error.
struct Imported {
  std::string error;
  std::vector<double> xyz;
  std::vector<int> tri;
};

Imported import_in_process(const std::string& path) {
  Imported r;
  Assimp::Importer importer;
  // validate first: a truncated file must not reach the other steps
  const aiScene* sc = importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (!sc || !sc->mRootNode || sc->mNumMeshes == 0) {
    r.error = importer.GetErrorString();
    if (r.error.empty()) r.error = "no mesh in the file";
    return r;
  }
  unsigned long long total = 0;
  for (unsigned k = 0; k < sc->mNumMeshes; ++k) total += sc->mMeshes[k]->mNumVertices;
  if (total > static_cast<unsigned long long>(kMaxMeshVertices)) {
    r.error = "has " + std::to_string(total) + " vertices (at most " + std::to_string(kMaxMeshVertices) + ")";
    return r;
  }
  for (unsigned k = 0; k < sc->mNumMeshes; ++k) {
    const aiMesh* mesh = sc->mMeshes[k];
    const int base = static_cast<int>(r.xyz.size() / 3);
    for (unsigned i = 0; i < mesh->mNumVertices; ++i)
      for (int c = 0; c < 3; ++c) r.xyz.push_back(mesh->mVertices[i][static_cast<unsigned>(c)]);
    for (unsigned i = 0; i < mesh->mNumFaces; ++i) {
      const aiFace& face = mesh->mFaces[i];
      if (face.mNumIndices != 3) continue;  // points and lines
      for (int c = 0; c < 3; ++c) r.tri.push_back(base + static_cast<int>(face.mIndices[c]));
    }
  }
  return r;
}

bool write_all(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w, n -= size_t(w);
  }
  return true;
}

template <class T>
bool write_vector(int fd, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  return write_all(fd, &n, sizeof n) && (n == 0 || write_all(fd, v.data(), n * sizeof(T)));
}

template <class T>
bool read_vector(const std::string& bytes, size_t& at, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (bytes.size() - at < sizeof n) return false;
  std::memcpy(&n, bytes.data() + at, sizeof n);
  at += sizeof n;
  if (n > (bytes.size() - at) / sizeof(T)) return false;
  v.resize(n);
  if (n > 0) std::memcpy(v.data(), bytes.data() + at, n * sizeof(T));
  at += n * sizeof(T);
  return true;
}

/// Seconds the importer may take before it is stopped: 10 s plus 1 s per MB of file (assimp reads
/// well over 1 MB/s; a malformed PLY header made it loop forever, found by tests/fuzz/fuzz_mesh).
int import_timeout_s(const std::string& path) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  return 10 + (ec ? 0 : static_cast<int>(bytes >> 20));
}

// assimp runs in a child process: a malformed file that crashes or hangs the importer (assimp
// 5.2's binary PLY reader reads out of bounds on a corrupted header, found by tests/fuzz/fuzz_mesh)
// becomes an input error instead of taking the process down. The child only imports and sends
// the raw arrays through a pipe; every check and the welding run here. The CLI is single-threaded
// when it reads targets; a caller that imports while other threads run relies on glibc's
// fork-safe malloc in the child (no other locks are taken there).
Imported import_isolated(const std::string& path, const std::string& where) {
  int fd[2];
  if (::pipe(fd) != 0) return import_in_process(path);
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd[0]);
    ::close(fd[1]);
    return import_in_process(path);
  }
  if (pid == 0) {
    ::close(fd[0]);
    // die with the parent (a parent stopped while the importer loops must not leave it running),
    // and crash plainly: the parent reports the signal (no sanitizer or fuzzer handler in here)
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);  // the parent was already gone
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
    Imported r;
    try {
      r = import_in_process(path);
    } catch (const std::exception& e) {
      r.error = e.what();
    } catch (...) {
      r.error = "unknown error in the importer";
    }
    const std::vector<char> err(r.error.begin(), r.error.end());
    const bool ok = write_vector(fd[1], err) && write_vector(fd[1], r.xyz) && write_vector(fd[1], r.tri);
    ::close(fd[1]);
    ::_exit(ok ? 0 : 1);  // no destructors, no atexit handlers of the parent's state
  }
  ::close(fd[1]);
  std::string bytes;
  const int timeout_s = import_timeout_s(path);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  bool timed_out = false;
  for (std::array<char, 65536> buf{};;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd pfd{fd[0], POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = ::read(fd[0], buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buf.data(), size_t(n));
  }
  ::close(fd[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const std::string subject = where + ": mesh '" + path + "'";
  if (timed_out)
    throw InvalidInput(subject + ": the importer (assimp) did not finish within " + std::to_string(timeout_s) + " s (a malformed file?)");
  if (WIFSIGNALED(status))
    throw InvalidInput(subject + ": the importer (assimp) crashed on this file (" + strsignal(WTERMSIG(status)) +
                       "): the file is malformed");
  Imported r;
  std::vector<char> err;
  size_t at = 0;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !read_vector(bytes, at, err) || !read_vector(bytes, at, r.xyz) ||
      !read_vector(bytes, at, r.tri))
    throw InvalidInput(subject + ": the importer (assimp) ended without a result");
  r.error.assign(err.begin(), err.end());
  return r;
}

}  // namespace

LoadedMesh load_mesh(const std::string& path, const std::string& where) {
  check_input_file(path, "mesh file", kMaxBinaryFileBytes, where);
  const Imported imp = import_isolated(path, where);
  if (!imp.error.empty()) throw InvalidInput(where + ": cannot read mesh '" + path + "': " + imp.error);
  LoadedMesh m;
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  for (size_t i = 0; i + 2 < imp.xyz.size(); i += 3) v.emplace_back(imp.xyz[i], imp.xyz[i + 1], imp.xyz[i + 2]);
  for (size_t i = 0; i + 2 < imp.tri.size(); i += 3) {
    const Eigen::Vector3i t(imp.tri[i], imp.tri[i + 1], imp.tri[i + 2]);
    if (t.minCoeff() < 0 || t.maxCoeff() >= static_cast<int>(v.size()))
      throw InvalidInput(where + ": mesh '" + path + "': a face refers to vertex " + std::to_string(t.maxCoeff()) + " of " +
                         std::to_string(v.size()));
    f.push_back(t);
  }
  // Weld vertices closer than 1e-7 of the bounding-box diagonal (duplicated vertices across
  // meshes or seams, triangle soups, jittered exports): grid hash with that cell size.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& x : v)
    if (x.allFinite()) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double tol = v.empty() || !(hi - lo).allFinite() ? 0.0 : 1e-7 * (hi - lo).norm();
  std::map<std::array<long long, 3>, std::vector<int>> grid;
  std::vector<int> remap(v.size());
  std::vector<Eigen::Vector3d> uv;
  auto cell = [&](const Eigen::Vector3d& x) {
    std::array<long long, 3> c{};
    for (int k = 0; k < 3; ++k) c[size_t(k)] = tol > 0 ? static_cast<long long>(std::floor((x[k] - lo[k]) / tol)) : 0;
    return c;
  };
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].allFinite()) {  // kept as is: make_mesh_field rejects it with its own message
      remap[i] = static_cast<int>(uv.size());
      uv.push_back(v[i]);
      continue;
    }
    const auto c = cell(v[i]);
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (int u : it->second)
            if ((uv[size_t(u)] - v[i]).norm() <= tol) {
              found = u;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(uv.size());
      uv.push_back(v[i]);
      grid[c].push_back(found);
    }
    remap[i] = found;
  }
  m.V.resize(static_cast<Eigen::Index>(uv.size()), 3);
  for (size_t i = 0; i < uv.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = uv[i].transpose();
  std::vector<Eigen::Vector3i> kept;
  for (auto t : f) {
    for (int k = 0; k < 3; ++k) t[k] = remap[t[k]];
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) kept.push_back(t);
  }
  if (kept.empty()) throw InvalidInput(where + ": mesh '" + path + "' has no triangles");
  {
    const double diag = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
    if (plane_deviation(m.V) <= 1e-9 * diag)
      throw InvalidInput(where + ": mesh '" + path + "' is planar (" + std::to_string(kept.size()) + " triangles, " +
                         std::to_string(m.V.rows()) + " vertices in one plane): a masonry vault under vertical loads needs curvature");
  }
  m.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = kept[i].transpose();
  return m;
}

}  // namespace masonry::gen
