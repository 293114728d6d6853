// MPI's world (OpenMPI): initialised only when mpirun (or another PMI launcher) started the
// process, so a plain `manylight render` never touches MPI. Messages are bytes; waits poll
// with MPI_Test every millisecond and give up on a stop request (comm.h).
#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "render/comm.h"
#include "render/interrupt.h"

namespace ml {

namespace {

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

bool g_initialised = false;

class MpiWorld final : public Comm {
 public:
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void start() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  void send(int to, int tag, const std::string& bytes) override {
    if (bytes.size() > size_t(INT32_MAX)) fail("a message of {} bytes is too large for MPI", bytes.size());
    MPI_Request req;
    MPI_Isend(bytes.data(), int(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD, &req);
    wait(req, "sending to", to);
  }
  std::string receive(int from, int tag) override {
    int flag = 0;
    MPI_Status status;
    for (;;) {
      MPI_Iprobe(from, tag, MPI_COMM_WORLD, &flag, &status);
      if (flag) break;
      check_stop("waiting for", from);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    std::string bytes(size_t(count), '\0');
    MPI_Recv(bytes.data(), count, MPI_BYTE, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return bytes;
  }

 private:
  void check_stop(const char* doing, int peer) const {
    if (stop_requested())
      throw JobStopped(fmt::format("rank {} of {} was stopped (signal {}) while {} rank {}", rank_, size_, stop_signal(),
                                   doing, peer),
                       stop_signal());
  }
  void wait(MPI_Request& req, const char* doing, int peer) {
    for (int done = 0;;) {
      MPI_Test(&req, &done, MPI_STATUS_IGNORE);
      if (done) return;
      if (stop_requested()) {
        MPI_Cancel(&req);
        check_stop(doing, peer);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  int rank_ = 0, size_ = 1;
};

MpiWorld g_world;

}  // namespace

CommSession::CommSession(int& argc, char**& argv) {
  if (!launched_by_mpirun()) return;
  int provided = 0;
  // Only the main thread calls MPI; the TBB workers never do.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_initialised = true;
  g_world.start();
}

CommSession::~CommSession() {
  if (g_initialised) MPI_Finalize();
}

Comm& world() { return g_world; }
bool mpi_built() { return true; }

void abort_other_ranks(int code) {
  if (g_initialised && g_world.size() > 1) MPI_Abort(MPI_COMM_WORLD, code);
}

}  // namespace ml
