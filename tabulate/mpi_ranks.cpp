#include "tabulate/mpi_ranks.hpp"

#include <mpi.h>

#include <climits>
#include <cstdlib>
#include <stdexcept>

namespace elbow::model {
namespace {

constexpr int kColumnTag = 17;
constexpr int kRequestTag = 18;
constexpr int kGrantTag = 19;

}  // namespace

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

Ranks& Ranks::world() {
  static Ranks w;
  return w;
}

Ranks::Ranks() {
  if (!launched_by_mpi()) return;
  int provided = 0;
  // Worker threads never call MPI; the main thread does all messaging.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  initialised_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Ranks::~Ranks() {
  int finalised = 0;
  if (initialised_ && MPI_Finalized(&finalised) == MPI_SUCCESS && !finalised) MPI_Finalize();
}

void Ranks::broadcast(std::string& bytes) const {
  if (size_ == 1) return;
  unsigned long long n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  if (n > INT_MAX) throw std::runtime_error("MPI broadcast larger than 2 GiB");
  bytes.resize(n);
  MPI_Bcast(bytes.data(), int(n), MPI_BYTE, 0, MPI_COMM_WORLD);
}

void Ranks::send_to_root(const std::string& bytes) const {
  if (bytes.size() > INT_MAX) throw std::runtime_error("MPI message larger than 2 GiB");
  MPI_Send(bytes.data(), int(bytes.size()), MPI_BYTE, 0, kColumnTag, MPI_COMM_WORLD);
}

std::vector<std::string> Ranks::receive_at_root() const {
  std::vector<std::string> out;
  if (size_ == 1) return out;
  while (true) {
    int waiting = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kColumnTag, MPI_COMM_WORLD, &waiting, &status);
    if (!waiting) return out;
    int n = 0;
    MPI_Get_count(&status, MPI_BYTE, &n);
    std::string bytes(std::size_t(n), '\0');
    MPI_Recv(bytes.data(), n, MPI_BYTE, status.MPI_SOURCE, kColumnTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    out.push_back(std::move(bytes));
  }
}

void Ranks::request_work() const {
  int nothing = 0;
  MPI_Send(&nothing, 1, MPI_INT, 0, kRequestTag, MPI_COMM_WORLD);
}

std::vector<int> Ranks::work_requests() const {
  std::vector<int> from;
  if (size_ == 1) return from;
  while (true) {
    int waiting = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD, &waiting, &status);
    if (!waiting) return from;
    int nothing = 0;
    MPI_Recv(&nothing, 1, MPI_INT, status.MPI_SOURCE, kRequestTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    from.push_back(status.MPI_SOURCE);
  }
}

void Ranks::grant_work(int to_rank, long index) const {
  MPI_Send(&index, 1, MPI_LONG, to_rank, kGrantTag, MPI_COMM_WORLD);
}

bool Ranks::receive_grant(long& index) const {
  int waiting = 0;
  MPI_Iprobe(0, kGrantTag, MPI_COMM_WORLD, &waiting, MPI_STATUS_IGNORE);
  if (!waiting) return false;
  MPI_Recv(&index, 1, MPI_LONG, 0, kGrantTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return true;
}

void Ranks::abort(int exit_code) const {
  if (initialised_) MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::_Exit(exit_code);
}

}  // namespace elbow::model
