#include "tabulate/tabulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "equilibrium/lever_arms.hpp"
#include "equilibrium/node_fields.hpp"
#include "common/errors.hpp"
#include "model/attachment_lever_arms.hpp"

namespace elbow::model {
namespace {

// %a: the exact binary value, so a checkpoint matches only the very same grid.
std::string exact_list(const std::vector<double>& v) {
  std::string s;
  char buf[40];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%a", i ? "," : "", v[i]);
    s += buf;
  }
  return s;
}

double round_12_digits(double v) {
  if (v == 0.0) return 0.0;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

eq::MuscleTable not_computed(const TabulationJob& job) {
  eq::MuscleTable m;
  m.alpha = job.alpha;
  const auto nt = Eigen::Index(job.theta_deg.size()), na = Eigen::Index(job.alpha.size());
  m.force_N = eq::RowMatrixXd::Constant(nt, na, std::numeric_limits<double>::quiet_NaN());
  m.converged = eq::RowMatrixXu8::Zero(nt, na);
  return m;
}

const ColumnResult& column_of(const ColumnMap& columns, int muscle, Eigen::Index i, Eigen::Index na) {
  const auto it = columns.find(ColumnId{muscle, int(i)});
  if (it == columns.end())
    throw std::logic_error(std::string("assemble_table: missing column ") + kMuscleNames[std::size_t(muscle)] +
                           " theta index " + std::to_string(i));
  if (Eigen::Index(it->second.points.size()) != na) throw std::logic_error("assemble_table: column of the wrong length");
  return it->second;
}

// Node n = i · n_alpha + j of the table from point j of column i: every declared field of the
// solves the job ran, each at data()[n · width + k] (node_fields.hpp), then the fibre fields.
void copy_point(const ColumnOutputs& out, const PointResult& p, std::size_t n, std::size_t n_field,
                eq::MuscleTable& m) {
  eq::for_each_node_field([&](const auto& f) {
    if (!out.carries(f.solve)) return;
    for (std::size_t k = 0; k < std::size_t(f.width); ++k) eq::table_entry(f, m, n, k) = eq::component(p.*f.value, k);
  });
  for (const eq::FibreField& f : eq::kFibreFields)
    if (out.carries_fibres(f.solve))
      std::copy((p.*f.value).begin(), (p.*f.value).end(), (m.*f.table).begin() + std::ptrdiff_t(n * n_field));
}

// The columns' warm-start states, in θ-major node order, into m.
void copy_warm_states(const ColumnResult& c, eq::MuscleTable& m, std::vector<std::array<std::int32_t, 2>>& nodes) {
  for (const WarmState& w : c.warm_states) {
    if (nodes.empty()) m.warm_state_size = int(w.U.size());
    if (int(w.U.size()) != m.warm_state_size) throw std::logic_error("assemble_table: warm states of different sizes");
    nodes.push_back({c.theta_index, w.alpha_index});
    m.warm_state.insert(m.warm_state.end(), w.U.begin(), w.U.end());
  }
}

eq::MuscleTable muscle_table(const TabulationJob& job, const ColumnMap& columns, int muscle) {
  const auto nt = Eigen::Index(job.theta_deg.size()), na = Eigen::Index(job.alpha.size());
  const ColumnOutputs out = job.outputs();
  eq::MuscleTable m;
  m.alpha = job.alpha;
  eq::for_each_node_field([&](const auto& f) {
    if (!out.carries(f.solve)) return;
    if (f.width == 1) (m.*f.table).resize(nt, na);
    else (m.*f.table).resize(nt * na, f.width);
  });
  std::vector<std::array<std::int32_t, 2>> warm_nodes;
  for (Eigen::Index i = 0; i < nt; ++i) {
    const ColumnResult& c = column_of(columns, muscle, i, na);
    const std::size_t n_field = std::size_t(c.n_elements) * 27;
    if (job.fields || job.no_contact_fields) m.n_elements = c.n_elements;
    for (const eq::FibreField& f : eq::kFibreFields)
      if (out.carries_fibres(f.solve)) (m.*f.table).resize(std::size_t(nt * na) * n_field);
    for (Eigen::Index j = 0; j < na; ++j)
      copy_point(out, c.points[std::size_t(j)], std::size_t(i * na + j), n_field, m);
    copy_warm_states(c, m, warm_nodes);
  }
  m.warm_state_node.resize(Eigen::Index(warm_nodes.size()), 2);
  for (std::size_t k = 0; k < warm_nodes.size(); ++k)
    for (int c = 0; c < 2; ++c) m.warm_state_node(Eigen::Index(k), c) = warm_nodes[k][std::size_t(c)];
  return m;
}

}  // namespace

ColumnOutputs TabulationJob::outputs() const {
  ColumnOutputs out;
  out.fields = fields;
  out.no_contact = no_contact || no_contact_fields;
  out.no_contact_fields = no_contact_fields;
  out.warm_theta = nearest_nodes(theta_deg, {std::begin(kWarmStateTheta_deg), std::end(kWarmStateTheta_deg)});
  out.warm_alpha = nearest_nodes(alpha, {std::begin(kWarmStateAlpha), std::end(kWarmStateAlpha)});
  return out;
}

std::string TabulationJob::checkpoint_header() const {
  std::ostringstream h;
  // Version 9: columns come from segment chains (job_segments) walked away from each muscle's
  // stress-free posture θ_s at the highest α, each column descending, the rows at
  // α <= kSweepAlphaMax walked back in θ, a failed node retried from the next node outward at
  // its α and, failing that, solved cold from the stress-free state (passive in θ first, as
  // every cold solve); the companion without contact takes the contact state wherever that
  // touches no bone; column records carry the warm-start states. Another version walked
  // otherwise or recorded otherwise, so it is refused.
  h << "elbow tabulate checkpoint 9\n"
    << "segment_columns = " << kSegmentColumns << ", chain at alpha max, columns descending, "
    << "alpha <= " << kSweepAlphaMax << " walked back, failed nodes retried from the outer neighbour, then cold, "
    << "cold solves passive in theta first, companions take contact states touching no bone, "
    << "warm-start states kept\n"
    << "model_sha256 = " << model.sha256 << "\n"
    << "theta_deg = " << exact_list(theta_deg) << "\n"
    << "alpha = " << exact_list(alpha) << "\n"
    << "muscles = " << (compute[0] ? "biceps " : "") << (compute[1] ? "triceps" : "") << "\n"
    << "fields = " << (fields ? 1 : 0) << "\n"
    << "no_contact = " << (outputs().no_contact ? 1 : 0) << " fields " << (no_contact_fields ? 1 : 0) << "\n";
  return h.str();
}

namespace {

double walk_start_deg(const ModelConfig& config, int muscle) {
  return config.muscle(kMuscleNames[std::size_t(muscle)]).geometry.stress_free_angle_deg;
}

}  // namespace

std::vector<Segment> job_segments(const TabulationJob& job) {
  std::vector<Segment> segments;
  for (int m = 0; m < 2; ++m) {
    if (!job.compute[std::size_t(m)]) continue;
    // Each side of the muscle's stress-free posture θ_s in walking order: upward from the first
    // node ≥ θ_s, downward below it (docs/model.md §4: the biceps' θ_s is near 150°, the triceps'
    // near 10°, so each walks one way over almost the whole range).
    const double theta_s = walk_start_deg(job.model.config, m);
    std::vector<int> up, down;
    for (int i = 0; i < int(job.theta_deg.size()); ++i)
      if (job.theta_deg[std::size_t(i)] >= theta_s) up.push_back(i);
    for (int i = int(job.theta_deg.size()) - 1; i >= 0; --i)
      if (job.theta_deg[std::size_t(i)] < theta_s) down.push_back(i);
    for (const std::vector<int>* side : {&up, &down})
      for (std::size_t k = 0; k < side->size(); k += kSegmentColumns) {
        Segment seg;
        seg.muscle = m;
        const std::size_t end = std::min(side->size(), k + kSegmentColumns);
        seg.theta_indices.assign(side->begin() + std::ptrdiff_t(k), side->begin() + std::ptrdiff_t(end));
        if (end < side->size()) seg.outer_index = (*side)[end];
        segments.push_back(std::move(seg));
      }
  }
  return segments;
}

std::vector<ColumnId> job_columns(const TabulationJob& job) {
  std::vector<ColumnId> cols;
  for (const Segment& s : job_segments(job))
    for (int i : s.theta_indices) cols.push_back({s.muscle, i});
  return cols;
}

std::size_t SegmentWork::n_wanted() const { return std::size_t(std::count(wanted.begin(), wanted.end(), true)); }

std::vector<SegmentWork> plan_segments(const TabulationJob& job, const std::vector<ColumnId>& todo) {
  const std::set<ColumnId> want(todo.begin(), todo.end());
  std::vector<SegmentWork> out;
  for (Segment& s : job_segments(job)) {
    SegmentWork w;
    for (int i : s.theta_indices) w.wanted.push_back(want.count(ColumnId{s.muscle, i}) > 0);
    const std::size_t n = w.n_wanted();
    if (n == 0) continue;
    // Measured on the default mesh, in point solves: ≈ 0.25 per degree of the walk from θ_s to
    // the first node, 0.5 per chain step, one per α point.
    const double theta_s = walk_start_deg(job.model.config, s.muscle);
    std::size_t last = w.wanted.size();
    while (!w.wanted[last - 1]) --last;
    w.cost = 0.25 * std::abs(job.theta_deg[std::size_t(s.theta_indices.front())] - theta_s) + 0.5 * double(last) +
             double(n * job.alpha.size());
    w.segment = std::move(s);
    out.push_back(std::move(w));
  }
  std::stable_sort(out.begin(), out.end(), [](const SegmentWork& a, const SegmentWork& b) { return a.cost > b.cost; });
  return out;
}

ColumnPool::ColumnPool(const TabulationJob& job, std::vector<SegmentWork> segments, int threads, Dealing dealing)
    : job_(job), work_(std::move(segments)), dealing_(dealing) {
  for (const SegmentWork& w : work_) n_columns_ += w.n_wanted();
  const int n = std::max(1, std::min<int>(threads, int(work_.size())));
  for (int t = 0; t < n && !work_.empty(); ++t) threads_.emplace_back([this] { work(); });
}

ColumnPool::~ColumnPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  granted_ready_.notify_all();
  for (std::thread& t : threads_) t.join();
}

bool ColumnPool::all_collected() {
  std::lock_guard lock(mutex_);
  if (dealing_ == Dealing::all) return collected_ == n_columns_;
  return grants_ended_ && granted_.empty() && n_ended_ == int(threads_.size()) && finished_.empty();
}

bool ColumnPool::wants_work() {
  std::lock_guard lock(mutex_);
  return dealing_ == Dealing::granted && !grants_ended_ && n_idle_ > int(granted_.size());
}

void ColumnPool::grant(std::size_t segment_index) {
  {
    std::lock_guard lock(mutex_);
    if (segment_index >= work_.size()) throw std::logic_error("ColumnPool::grant: no such segment");
    granted_.push_back(segment_index);
  }
  granted_ready_.notify_one();
}

void ColumnPool::end_grants() {
  {
    std::lock_guard lock(mutex_);
    grants_ended_ = true;
  }
  granted_ready_.notify_all();
}

const Eigen::VectorXd& ColumnPool::reference_state(int muscle) {
  // Solved once, by whichever thread needs it first; the others wait for it.
  std::call_once(reference_once_[std::size_t(muscle)], [&] {
    reference_[std::size_t(muscle)] = solve_reference_state(job_.model.config, kMuscleNames[std::size_t(muscle)]);
  });
  return reference_[std::size_t(muscle)];
}

const Eigen::VectorXd& ColumnPool::no_contact_reference_state(int muscle) {
  std::call_once(free_reference_once_[std::size_t(muscle)], [&] {
    free_reference_[std::size_t(muscle)] =
        solve_reference_state(job_.model.config, kMuscleNames[std::size_t(muscle)], false);
  });
  return free_reference_[std::size_t(muscle)];
}

void ColumnPool::work() {
  try {
    std::array<std::unique_ptr<ColumnSolver>, 2> solvers;
    while (true) {
      const SegmentWork* w = nullptr;
      {
        std::unique_lock lock(mutex_);
        if (dealing_ == Dealing::all) {
          if (stop_ || error_ || next_ >= work_.size()) return;
          w = &work_[next_++];
        } else {
          ++n_idle_;
          granted_ready_.wait(lock, [&] { return stop_ || error_ || grants_ended_ || !granted_.empty(); });
          --n_idle_;
          if (stop_ || error_ || granted_.empty()) {
            ++n_ended_;
            return;
          }
          w = &work_[granted_.front()];
          granted_.pop_front();
        }
      }
      const int m = w->segment.muscle;
      auto& solver = solvers[std::size_t(m)];
      if (!solver)
        solver = std::make_unique<ColumnSolver>(job_.model.config, m, reference_state(m),
                                                job_.outputs().no_contact ? &no_contact_reference_state(m) : nullptr);
      solver->solve_segment(w->segment.theta_indices, job_.theta_deg, w->wanted, job_.alpha, job_.outputs(),
                            [this](ColumnResult r) {
                              {
                                std::lock_guard lock(mutex_);
                                finished_.push_back(std::move(r));
                              }
                              ready_.notify_one();
                            },
                            w->segment.outer_index);
      std::lock_guard lock(mutex_);
      if (stop_) return;
    }
  } catch (...) {
    {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    ready_.notify_one();
  }
}

std::vector<ColumnResult> ColumnPool::collect(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  ready_.wait_for(lock, timeout, [&] { return !finished_.empty() || error_; });
  if (error_) std::rethrow_exception(error_);
  std::vector<ColumnResult> out;
  out.swap(finished_);
  collected_ += out.size();
  return out;
}

eq::ForceTable assemble_table(const TabulationJob& job, const ColumnMap& columns,
                              const std::array<const eq::MuscleTable*, 2>& copied) {
  eq::ForceTable t;
  t.model_sha256 = job.model.sha256;
  t.model_config = job.model.text;
  t.created_utc = utc_now();
  t.generator = "elbow tabulate 0.1.0";
  t.theta_deg = job.theta_deg;
  for (int m = 0; m < 2; ++m) {
    eq::MuscleTable& target = m == 0 ? t.biceps : t.triceps;
    if (job.compute[std::size_t(m)])
      target = muscle_table(job, columns, m);
    else if (copied[std::size_t(m)])
      target = *copied[std::size_t(m)];
    else
      target = not_computed(job);
  }
  const ModelConfig& c = job.model.config;
  t.lever_arms = c.lever_arm_source == LeverArmSource::model_geometry
                     ? model_lever_arms(c, job.theta_deg)
                     : eq::LeverArms::sample_paper_polynomial(job.theta_deg, c.forearm_length_mm);
  return t;
}

std::vector<double> parse_axis(const std::string& text, const std::string& what) {
  auto number = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size() || !std::isfinite(v))
      throw InputError(what + ": \"" + s + "\" is not a number (expected start:stop:step or a comma list)");
    return v;
  };
  std::vector<double> v;
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
    if (parts.size() != 3) throw InputError(what + ": expected start:stop:step, got \"" + text + "\"");
    const double a = number(parts[0]), b = number(parts[1]), step = number(parts[2]);
    if (!(step > 0.0) || b < a) throw InputError(what + ": need start <= stop and step > 0 in \"" + text + "\"");
    const double count = std::floor((b - a) / step + 1e-9);
    if (count + 1 > double(eq::kMaxAxisLength))
      throw InputError(what + ": more than the cap of " + std::to_string(eq::kMaxAxisLength) + " values in \"" + text +
                       "\" (docs/tabulate.md)");
    for (int i = 0; i <= int(count); ++i) v.push_back(round_12_digits(a + i * step));
  } else {
    std::stringstream ss(text);
    for (std::string p; std::getline(ss, p, ',');) v.push_back(number(p));
    if (v.size() > eq::kMaxAxisLength)
      throw InputError(what + ": " + std::to_string(v.size()) + " values, more than the cap of " +
                       std::to_string(eq::kMaxAxisLength) + " (docs/tabulate.md)");
  }
  if (v.size() < 2) throw InputError(what + ": needs at least 2 values, got \"" + text + "\"");
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1])) throw InputError(what + ": values must be strictly increasing in \"" + text + "\"");
  return v;
}

}  // namespace elbow::model
