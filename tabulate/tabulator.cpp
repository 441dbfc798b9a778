#include "tabulate/tabulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <sstream>

#include "equilibrium/lever_arms.hpp"
#include "fe_core/errors.hpp"
#include "tabulate/attachment_lever_arms.hpp"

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

eq::MuscleTable muscle_table(const TabulationJob& job, const ColumnMap& columns, int muscle) {
  const auto nt = Eigen::Index(job.theta_deg.size()), na = Eigen::Index(job.alpha.size());
  eq::MuscleTable m;
  m.alpha = job.alpha;
  m.force_N.resize(nt, na);
  m.converged.resize(nt, na);
  m.contact_force_N.resize(nt, na);
  m.contact_normal_integral_N.resize(nt, na);
  m.hinge_moment_Nmm.resize(nt, na);
  m.residual_norm.resize(nt, na);
  m.newton_iterations.resize(nt, na);
  m.reaction_N.resize(nt * na, 3);
  for (Eigen::Index i = 0; i < nt; ++i) {
    const auto it = columns.find(ColumnId{muscle, int(i)});
    if (it == columns.end())
      throw std::logic_error(std::string("assemble_table: missing column ") + kMuscleNames[std::size_t(muscle)] +
                             " theta index " + std::to_string(i));
    const ColumnResult& c = it->second;
    if (Eigen::Index(c.points.size()) != na) throw std::logic_error("assemble_table: column of the wrong length");
    if (job.fields) {
      m.n_elements = c.n_elements;
      m.fibre_stretch.resize(std::size_t(nt * na) * std::size_t(c.n_elements) * 27);
    }
    for (Eigen::Index j = 0; j < na; ++j) {
      const PointResult& p = c.points[std::size_t(j)];
      m.force_N(i, j) = p.force_N;
      m.converged(i, j) = p.converged;
      m.contact_force_N(i, j) = p.contact_force_N;
      m.contact_normal_integral_N(i, j) = p.contact_normal_integral_N;
      m.hinge_moment_Nmm(i, j) = p.hinge_moment_Nmm;
      m.residual_norm(i, j) = p.residual_N;
      m.newton_iterations(i, j) = p.newton_iterations;
      for (int k = 0; k < 3; ++k) m.reaction_N(i * na + j, k) = p.reaction_N[std::size_t(k)];
      if (job.fields)
        std::copy(p.fibre_stretch.begin(), p.fibre_stretch.end(),
                  m.fibre_stretch.begin() + std::ptrdiff_t(std::size_t(i * na + j) * p.fibre_stretch.size()));
    }
  }
  return m;
}

}  // namespace

std::string TabulationJob::checkpoint_header() const {
  std::ostringstream h;
  h << "elbow tabulate checkpoint 1\n"
    << "model_sha256 = " << model.sha256 << "\n"
    << "theta_deg = " << exact_list(theta_deg) << "\n"
    << "alpha = " << exact_list(alpha) << "\n"
    << "muscles = " << (compute[0] ? "biceps " : "") << (compute[1] ? "triceps" : "") << "\n"
    << "fields = " << (fields ? 1 : 0) << "\n";
  return h.str();
}

std::vector<ColumnId> job_columns(const TabulationJob& job) {
  std::vector<ColumnId> cols;
  for (int i = 0; i < int(job.theta_deg.size()); ++i)
    for (int m = 0; m < 2; ++m)
      if (job.compute[std::size_t(m)]) cols.push_back({m, i});
  const double theta0 = job.model.config.reference_angle_deg;
  std::stable_sort(cols.begin(), cols.end(), [&](const ColumnId& a, const ColumnId& b) {
    return std::abs(job.theta_deg[std::size_t(a.theta_index)] - theta0) >
           std::abs(job.theta_deg[std::size_t(b.theta_index)] - theta0);
  });
  return cols;
}

ColumnPool::ColumnPool(const TabulationJob& job, std::vector<ColumnId> columns, int threads)
    : job_(job), columns_(std::move(columns)) {
  const int n = std::max(1, std::min<int>(threads, int(columns_.size())));
  for (int t = 0; t < n && !columns_.empty(); ++t) threads_.emplace_back([this] { work(); });
}

ColumnPool::~ColumnPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  for (std::thread& t : threads_) t.join();
}

const Eigen::VectorXd& ColumnPool::reference_state(int muscle) {
  // Solved once, by whichever thread needs it first; the others wait for it.
  std::call_once(reference_once_[std::size_t(muscle)], [&] {
    reference_[std::size_t(muscle)] = solve_reference_state(job_.model.config, kMuscleNames[std::size_t(muscle)]);
  });
  return reference_[std::size_t(muscle)];
}

void ColumnPool::work() {
  try {
    std::array<std::unique_ptr<ColumnSolver>, 2> solvers;
    while (true) {
      ColumnId id;
      {
        std::lock_guard lock(mutex_);
        if (stop_ || error_ || next_ >= columns_.size()) return;
        id = columns_[next_++];
      }
      auto& solver = solvers[std::size_t(id.muscle)];
      if (!solver) solver = std::make_unique<ColumnSolver>(job_.model.config, id.muscle, reference_state(id.muscle));
      ColumnResult r = solver->solve(id.theta_index, job_.theta_deg[std::size_t(id.theta_index)], job_.alpha, job_.fields);
      {
        std::lock_guard lock(mutex_);
        finished_.push_back(std::move(r));
      }
      ready_.notify_one();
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
    if (count > 1e6) throw InputError(what + ": too many values in \"" + text + "\"");
    for (int i = 0; i <= int(count); ++i) v.push_back(round_12_digits(a + i * step));
  } else {
    std::stringstream ss(text);
    for (std::string p; std::getline(ss, p, ',');) v.push_back(number(p));
  }
  if (v.size() < 2) throw InputError(what + ": needs at least 2 values, got \"" + text + "\"");
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1])) throw InputError(what + ": values must be strictly increasing in \"" + text + "\"");
  return v;
}

}  // namespace elbow::model
