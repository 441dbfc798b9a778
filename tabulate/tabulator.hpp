#pragma once
// The tabulation job (muscles × θ columns × α), the thread pool that solves its columns, and
// the assembly of finished columns into a schema-v2 force table (docs/model.md §9).
#include <array>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "equilibrium/table_file.hpp"
#include "tabulate/column_solver.hpp"
#include "model/model_config.hpp"

namespace elbow::model {

// A table keeps the contact solve's FE state at the job's nodes nearest to these (θ every 10°
// over 10–150°, α every 0.2: 90 states per muscle on the default grid), for live
// solves to start from (docs/tabulate.md, "Warm-start states").
inline constexpr double kWarmStateTheta_deg[] = {10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150};
inline constexpr double kWarmStateAlpha[] = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};

struct TabulationJob {
  LoadedModel model;
  std::vector<double> theta_deg, alpha;   // strictly increasing, inside [10°, 150°] × [0, 1]
  std::array<bool, 2> compute{true, true};  // per kMuscleNames: solve this muscle's columns
  bool fields = false;                      // store fibre stretch at every Gauss point
  bool no_contact = false;                  // also solve every point without contact (force, convergence)
  bool no_contact_fields = false;           // and store those solves' fibre stretch (implies no_contact)

  // Also the nodes that keep their contact state: nearest to kWarmStateTheta_deg × kWarmStateAlpha.
  ColumnOutputs outputs() const;

  std::size_t points_per_column() const { return alpha.size(); }
  // Identifies the job in a checkpoint: model hash, exact grid, muscles, fields.
  std::string checkpoint_header() const;
};

struct ColumnId {
  int muscle = 0, theta_index = 0;
  auto operator<=>(const ColumnId&) const = default;
};

// The job's columns in a fixed order (by segment, see below).
std::vector<ColumnId> job_columns(const TabulationJob& job);

// A run of at most kSegmentColumns consecutive θ nodes of one muscle on one side of its
// stress-free posture θ_s, ordered away from θ_s (see column_solver.hpp). The layout depends on the job alone.
inline constexpr int kSegmentColumns = 12;
struct Segment {
  int muscle = 0;
  std::vector<int> theta_indices;
  int outer_index = -1;  // the next node outward (the next segment's first), -1 at the grid's end
};
std::vector<Segment> job_segments(const TabulationJob& job);

// A segment with the columns still to solve; cost is an estimate in point solves.
struct SegmentWork {
  Segment segment;
  std::vector<bool> wanted;
  double cost = 0.0;
  std::size_t n_wanted() const;
};
// The segments holding any of `todo`, most expensive first, so that threads and ranks finish
// together.
std::vector<SegmentWork> plan_segments(const TabulationJob& job, const std::vector<ColumnId>& todo);

// Solves segments on `threads` std::threads; each thread owns one model per muscle. The
// caller's thread collects the finished columns (and may write checkpoints, talk MPI, draw
// progress) while the workers run.
class ColumnPool {
 public:
  // Granted: the workers solve only the segments handed to them by grant() (MPI ranks take
  // their work from the root this way), and end after end_grants(); otherwise they take
  // every segment in order.
  enum class Dealing { all, granted };
  ColumnPool(const TabulationJob& job, std::vector<SegmentWork> segments, int threads, Dealing dealing = Dealing::all);
  ~ColumnPool();
  ColumnPool(const ColumnPool&) = delete;
  ColumnPool& operator=(const ColumnPool&) = delete;

  // Columns finished since the last call, after waiting up to `timeout` for the first one.
  // Rethrows the exception of a failed worker.
  std::vector<ColumnResult> collect(std::chrono::milliseconds timeout);
  // Every column solved and collected (granted: no more grants, and the workers are done).
  bool all_collected();

  // Granted dealing: more workers idle than segments granted and not yet taken.
  bool wants_work();
  void grant(std::size_t segment_index);
  void end_grants();

 private:
  void work();
  const Eigen::VectorXd& reference_state(int muscle);

  const TabulationJob& job_;
  std::vector<SegmentWork> work_;
  Dealing dealing_;
  std::size_t n_columns_ = 0, next_ = 0, collected_ = 0;
  std::deque<std::size_t> granted_;
  bool grants_ended_ = false;
  int n_idle_ = 0, n_ended_ = 0;
  const Eigen::VectorXd& no_contact_reference_state(int muscle);
  std::array<std::once_flag, 2> reference_once_, free_reference_once_;
  std::array<Eigen::VectorXd, 2> reference_, free_reference_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::condition_variable granted_ready_;  // wakes workers waiting for a grant
  std::vector<ColumnResult> finished_;
  std::exception_ptr error_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

using ColumnMap = std::map<ColumnId, ColumnResult>;

// The table of a job from its finished columns: computed muscles from `columns` (every
// column must be there), the others from `copied` (same grid; --only-changed) or, if there
// is none, as not computed (converged = 0, force NaN). Lever arms from the model's source.
eq::ForceTable assemble_table(const TabulationJob& job, const ColumnMap& columns,
                              const std::array<const eq::MuscleTable*, 2>& copied);

// Parses "start:stop:step" (inclusive, values rounded to 12 significant digits so 0:1:0.1
// gives 0.3, not 0.30000000000000004) or a comma list. Throws InputError naming `what`.
std::vector<double> parse_axis(const std::string& text, const std::string& what);

}  // namespace elbow::model
