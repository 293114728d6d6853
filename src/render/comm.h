// The processes of one render: MPI's world when manylight runs under mpirun (built with
// MANYLIGHT_MPI), else a single rank. Only the main thread calls these. Every wait polls, so a
// stop request (SIGTERM: mpirun sends it to every rank when one dies; SIGINT) ends a wait with
// JobStopped instead of hanging on a rank that is gone.
#pragma once
#include <string>

#include "core/error.h"

namespace ml {

class JobStopped : public Error {
 public:
  JobStopped(const std::string& what, int signal) : Error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

class Comm {
 public:
  virtual ~Comm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Point to point, waiting for completion; throw JobStopped on a stop request.
  virtual void send(int to, int tag, const std::string& bytes) = 0;
  virtual std::string receive(int from, int tag) = 0;
};

// Started by main() before anything else: MPI_Init when the process was launched by mpirun,
// MPI_Finalize at the end. Without MPI support, or outside mpirun, it does nothing.
class CommSession {
 public:
  CommSession(int& argc, char**& argv);
  ~CommSession();
  CommSession(const CommSession&) = delete;
  CommSession& operator=(const CommSession&) = delete;
};

Comm& world();
bool mpi_built();
// Ends every rank after an error in one (MPI_Abort); returns when there is one rank.
void abort_other_ranks(int code);

}  // namespace ml
