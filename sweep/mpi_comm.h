#pragma once
// The MPI calls of a sweep (internal to sweep/): rank 0 hands out job ids one at a time and
// receives every result line; other ranks ask for work and send results. Only the main thread
// calls MPI. Without MPI (MASONRY_HAVE_MPI undefined) every call but rank()/size() throws.
#include <string>

namespace masonry::sweep::mpi {

enum Tag : int { kRequest = 1, kResult = 2, kFinished = 3, kJob = 4 };

/// MPI_Init when launched by mpirun/srun (mpi_launched()), MPI_Finalize at exit.
void init();
void finalize();
int rank();
int size();

/// Rank 0 → all: broadcasts an int (e.g. "the output folder is usable").
int broadcast(int value);

// Worker side (rank > 0).
int request_job();  ///< blocks; a job id, or -1 when rank 0 has no more
void send_result(const std::string& line);
void send_finished();

// Coordinator side (rank 0).
struct Message {
  int source = -1, tag = 0;
  std::string body;
};
bool poll(Message& m);  ///< a waiting message, without blocking
void send_job(int dest, int id);

}  // namespace masonry::sweep::mpi
