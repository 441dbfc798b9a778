#include "tabulate/column_solver.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "fe_core/errors.hpp"

namespace elbow::model {
namespace {

constexpr std::uint32_t kColumnMagic = 0x314c4f43;  // "COL1"
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename T>
void put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Reads fixed-size values off the front of a byte string, refusing to run past its end.
class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  T get() {
    T value;
    take(&value, sizeof(T));
    return value;
  }
  void take(void* out, std::size_t n) {
    if (bytes_.size() - pos_ < n) throw InputError("column record is truncated");
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
  }
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

PointResult point_from(const MuscleState& s, bool fields) {
  PointResult p;
  p.converged = s.converged ? 1 : 0;
  p.newton_iterations = s.newton_iterations;
  p.residual_N = s.residual_N;
  if (s.converged) {
    p.force_N = s.force_N;
    p.hinge_moment_Nmm = s.hinge_moment_Nmm;
    p.contact_force_N = s.contact_force_N;
    p.contact_normal_integral_N = s.contact_normal_integral_N;
    p.reaction_N = {s.reaction_N[0], s.reaction_N[1], s.reaction_N[2]};
  } else {
    p.force_N = p.hinge_moment_Nmm = p.contact_force_N = p.contact_normal_integral_N = kNaN;
    p.reaction_N = {kNaN, kNaN, kNaN};
  }
  if (fields) p.fibre_stretch = s.fibre_stretch;  // NaN already when not converged
  return p;
}

}  // namespace

int muscle_index(const std::string& name) {
  for (std::size_t i = 0; i < kMuscleNames.size(); ++i)
    if (name == kMuscleNames[i]) return static_cast<int>(i);
  throw InputError("unknown muscle \"" + name + "\" (expected biceps or triceps)");
}

std::string encode_column(const ColumnResult& c) {
  std::string out;
  put(out, kColumnMagic);
  put(out, std::int32_t(c.muscle));
  put(out, std::int32_t(c.theta_index));
  put(out, std::int32_t(c.n_elements));
  put(out, std::int32_t(c.points.size()));
  const std::size_t n_field = std::size_t(c.n_elements) * 27;
  for (const PointResult& p : c.points) {
    put(out, p.converged);
    put(out, p.newton_iterations);
    for (double v : {p.force_N, p.hinge_moment_Nmm, p.residual_N, p.contact_force_N, p.contact_normal_integral_N,
                     p.reaction_N[0], p.reaction_N[1], p.reaction_N[2]})
      put(out, v);
    if (p.fibre_stretch.size() != n_field) throw std::logic_error("encode_column: fibre field of the wrong size");
    out.append(reinterpret_cast<const char*>(p.fibre_stretch.data()), n_field * sizeof(float));
  }
  return out;
}

ColumnResult decode_column(std::string_view bytes) {
  Reader r(bytes);
  if (r.get<std::uint32_t>() != kColumnMagic) throw InputError("column record has a wrong magic number");
  ColumnResult c;
  c.muscle = r.get<std::int32_t>();
  c.theta_index = r.get<std::int32_t>();
  c.n_elements = r.get<std::int32_t>();
  const std::int32_t n_points = r.get<std::int32_t>();
  if (c.muscle < 0 || c.muscle >= int(kMuscleNames.size()) || c.theta_index < 0 || c.n_elements < 0 || n_points < 0 ||
      std::size_t(n_points) > bytes.size())
    throw InputError("column record has an invalid header");
  c.points.resize(std::size_t(n_points));
  for (PointResult& p : c.points) {
    p.converged = r.get<std::uint8_t>();
    p.newton_iterations = r.get<std::int32_t>();
    p.force_N = r.get<double>();
    p.hinge_moment_Nmm = r.get<double>();
    p.residual_N = r.get<double>();
    p.contact_force_N = r.get<double>();
    p.contact_normal_integral_N = r.get<double>();
    for (double& v : p.reaction_N) v = r.get<double>();
    p.fibre_stretch.resize(std::size_t(c.n_elements) * 27);
    r.take(p.fibre_stretch.data(), p.fibre_stretch.size() * sizeof(float));
  }
  if (!r.at_end()) throw InputError("column record has trailing bytes");
  return c;
}

Eigen::VectorXd solve_reference_state(const ModelConfig& config, const std::string& muscle) {
  MuscleModel m(config, muscle);
  const MuscleState s = m.solve(config.reference_angle_deg, 0.0);
  if (!s.converged) throw NotConverged(muscle + ": reference state (pre-stretch at theta_0) failed: " + s.failure);
  return m.solver().state();
}

ColumnSolver::ColumnSolver(const ModelConfig& config, int muscle, const Eigen::VectorXd& reference_state)
    : muscle_(muscle), reference_(reference_state), model_(config, kMuscleNames.at(std::size_t(muscle))) {}

void ColumnSolver::solve_segment(const std::vector<int>& theta_indices, const std::vector<double>& theta_axis,
                                 const std::vector<bool>& wanted, const std::vector<double>& alpha, bool fields,
                                 const Emit& emit) {
  if (wanted.size() != theta_indices.size()) throw std::logic_error("solve_segment: wanted of the wrong size");
  const std::string name = kMuscleNames[std::size_t(muscle_)];
  std::size_t last = theta_indices.size();
  while (last > 0 && !wanted[last - 1]) --last;
  if (last == 0) return;
  if (!model_.restart_at(reference_, model_.config().reference_angle_deg))
    throw NotConverged(name + ": cached reference state did not converge");
  Eigen::VectorXd chain = reference_;  // converged α = 0 state the next chain step starts from
  double chain_theta = model_.config().reference_angle_deg;
  const int n_elements = model_.mesh().mesh.n_elements();
  for (std::size_t k = 0; k < last; ++k) {
    const double theta = theta_axis.at(std::size_t(theta_indices[k]));
    if (k > 0 && !model_.restart_at(chain, chain_theta))
      throw NotConverged(name + ": chain state at " + std::to_string(chain_theta) + " deg did not re-converge");
    const MuscleState at_zero = model_.solve(theta, 0.0);
    chain = model_.solver().state();  // the last converged state, also when this step failed
    chain_theta = model_.theta_deg();
    if (!wanted[k]) continue;
    ColumnResult c;
    c.muscle = muscle_;
    c.theta_index = theta_indices[k];
    c.n_elements = fields ? n_elements : 0;
    for (double a : alpha) {
      if (!at_zero.converged)
        c.points.push_back(point_from(at_zero, fields));  // no α = 0 state here: nothing to rise from
      else if (a == 0.0)
        c.points.push_back(point_from(at_zero, fields));
      else
        c.points.push_back(point_from(model_.solve(theta, a), fields));
    }
    emit(std::move(c));
  }
}

ColumnResult ColumnSolver::solve(int theta_index, double theta_deg, const std::vector<double>& alpha, bool fields) {
  std::vector<double> axis(std::size_t(theta_index) + 1, 0.0);
  axis[std::size_t(theta_index)] = theta_deg;
  ColumnResult out;
  solve_segment({theta_index}, axis, {true}, alpha, fields, [&](ColumnResult c) { out = std::move(c); });
  return out;
}

}  // namespace elbow::model
