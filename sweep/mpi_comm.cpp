// sweep/mpi_comm.h over OpenMPI's C API (compiled with MASONRY_HAVE_MPI), or the stubs without it.
#include "sweep/mpi_comm.h"

#include <stdexcept>
#include <vector>

#ifdef MASONRY_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only (no deprecated C++ bindings to link)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace masonry::sweep::mpi {

#ifdef MASONRY_HAVE_MPI
namespace {
int g_rank = 0, g_size = 1;
bool g_init = false;
}  // namespace

void init() {
  if (g_init) return;
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_init = true;
}
void finalize() {
  if (g_init) MPI_Finalize();
  g_init = false;
}
int rank() { return g_rank; }
int size() { return g_size; }

int broadcast(int value) {
  if (!g_init) return value;
  MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return value;
}

int request_job() {
  MPI_Send(nullptr, 0, MPI_CHAR, 0, kRequest, MPI_COMM_WORLD);
  int id = -1;
  MPI_Recv(&id, 1, MPI_INT, 0, kJob, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return id;
}
void send_result(const std::string& line) {
  MPI_Send(line.data(), static_cast<int>(line.size()), MPI_CHAR, 0, kResult, MPI_COMM_WORLD);
}
void send_finished() { MPI_Send(nullptr, 0, MPI_CHAR, 0, kFinished, MPI_COMM_WORLD); }

bool poll(Message& m) {
  if (!g_init) return false;
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return false;
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::vector<char> buf(static_cast<std::size_t>(n) + 1);
  MPI_Recv(buf.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  m.body.assign(buf.data(), static_cast<std::size_t>(n));
  return true;
}
void send_job(int dest, int id) { MPI_Send(&id, 1, MPI_INT, dest, kJob, MPI_COMM_WORLD); }

#else
namespace {
[[noreturn]] void none() { throw std::logic_error("sweep: this masonry was built without MPI"); }
}  // namespace
void init() { none(); }
void finalize() {}
int rank() { return 0; }
int size() { return 1; }
int broadcast(int value) { return value; }
int request_job() { none(); }
void send_result(const std::string&) { none(); }
void send_finished() { none(); }
bool poll(Message&) { return false; }
void send_job(int, int) { none(); }
#endif

}  // namespace masonry::sweep::mpi
