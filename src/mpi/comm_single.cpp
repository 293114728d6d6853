// The one-rank world of a build without MPI (MANYLIGHT_MPI off): nothing to send to.
#include "render/comm.h"

namespace ml {

namespace {
class SingleRank final : public Comm {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void send(int to, int, const std::string&) override { fail("no rank {} in a single-process render", to); }
  std::string receive(int from, int) override { fail("no rank {} in a single-process render", from); }
};
}  // namespace

CommSession::CommSession(int&, char**&) {}
CommSession::~CommSession() = default;

Comm& world() {
  static SingleRank single;
  return single;
}
bool mpi_built() { return false; }
void abort_other_ranks(int) {}

}  // namespace ml
