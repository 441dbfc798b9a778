#pragma once
// The MPI side of the tabulator, behind one small interface; mpi_ranks.cpp is the only
// translation unit that includes mpi.h. MPI is initialised only when the process was
// started by an MPI launcher (mpirun, srun), so ordinary `elbow` commands never pay for it;
// otherwise the world is this one process. Only the calling (main) thread talks MPI.
#include <string>
#include <vector>

namespace elbow::model {

class Ranks {
 public:
  static Ranks& world();
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;
  ~Ranks();  // finalises MPI if it was initialised

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }

  // Root's bytes replace every other rank's.
  void broadcast(std::string& bytes) const;
  // From a non-root rank to the root; blocks until the message is handed to MPI.
  void send_to_root(const std::string& bytes) const;
  // At the root: every message that has arrived, without waiting.
  std::vector<std::string> receive_at_root() const;

  // Dynamic dealing of work items (indices into a list every rank holds): a non-root rank
  // asks the root for one, the root answers with an index or -1 (no more work).
  void request_work() const;
  // At the root: the ranks whose requests have arrived, without waiting.
  std::vector<int> work_requests() const;
  void grant_work(int to_rank, long index) const;
  // At a non-root rank: the root's answer, if it has arrived (-1: no more work).
  bool receive_grant(long& index) const;
  // Ends every rank (mpirun reports exit_code); used when one rank cannot go on.
  [[noreturn]] void abort(int exit_code) const;

 private:
  Ranks();
  bool initialised_ = false;
  int rank_ = 0, size_ = 1;
};

// True if an MPI launcher started this process (OpenMPI, PMIx or PMI environment).
bool launched_by_mpi();

}  // namespace elbow::model
