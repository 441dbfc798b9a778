#pragma once
// Where muscle forces come from. The engine only sees ForceSource; TableForceSource serves a
// schema-v1 table through the bicubic interpolant. The live-FE source (tabulate/
// live_force_source.hpp, which needs the FE model and so cannot live in this library)
// implements the same interface and takes over the queries the table cannot answer with trust.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "equilibrium/bicubic.hpp"
#include "equilibrium/lever_arms.hpp"
#include "equilibrium/table_file.hpp"

namespace elbow::eq {

enum class Muscle { biceps, triceps };

struct ForceSample {
  SurfaceSample biceps;  // B(θ, α_B) and its derivatives, N
  SurfaceSample triceps; // T(θ, α_T) and its derivatives, N
  LeverArmSample levers;
  // The continuum moment's data (docs/equilibrium.md, "Continuum moment"): each muscle's
  // hinge moment M_B(θ, α_B), M_T(θ, α_T), N·mm, the moment of its insertion reactions about
  // the hinge axis. Filled only by evaluate_with_hinge_moments (has_hinge_moments true).
  SurfaceSample biceps_moment{}, triceps_moment{};
  bool has_hinge_moments = false;
  // Provenance: true where that muscle's force came from a live FE solve rather than the
  // table; fe_solves counts the FE solves this evaluation ran (0 for table data or a
  // cached live state). The engine sums them into Answer::source and Answer::fe_solves.
  bool biceps_live = false, triceps_live = false;
  int fe_solves = 0;
  bool trusted() const {
    return biceps.trusted && triceps.trusted && (!has_hinge_moments || (biceps_moment.trusted && triceps_moment.trusted));
  }
};

class ForceSource {
 public:
  virtual ~ForceSource() = default;
  virtual ForceSample evaluate(double theta_deg, double alpha_b, double alpha_t) const = 0;
  // Grid nodes used to scan for sign changes of the moment (interp and brent methods).
  virtual const std::vector<double>& theta_nodes() const = 0;
  virtual const std::vector<double>& alpha_nodes(Muscle muscle) const = 0;
  virtual std::string name() const = 0;  // reported as "source"
  // Whether the source knows each muscle's hinge moment (a table with hinge_moment_Nmm for
  // both muscles); continuum mode needs it. The base has none and its
  // evaluate_with_hinge_moments throws InputError.
  virtual bool has_hinge_moments() const { return false; }
  // evaluate() plus the hinge moments, interpolated (or solved) like the forces, from the
  // same FE states: one trust decision per muscle covers its force and its moment.
  virtual ForceSample evaluate_with_hinge_moments(double theta_deg, double alpha_b, double alpha_t) const;
};

class TableForceSource final : public ForceSource {
 public:
  // expected_model_sha256: when set and different from the table's model_sha256, every
  // query is untrusted (the table was made from another model).
  explicit TableForceSource(const ForceTable& table, std::optional<std::string> expected_model_sha256 = {});
  static TableForceSource from_file(const std::string& path, std::optional<std::string> expected_model_sha256 = {});

  ForceSample evaluate(double theta_deg, double alpha_b, double alpha_t) const override;
  const std::vector<double>& theta_nodes() const override { return biceps_.theta_nodes(); }
  const std::vector<double>& alpha_nodes(Muscle m) const override {
    return m == Muscle::biceps ? biceps_.alpha_nodes() : triceps_.alpha_nodes();
  }
  std::string name() const override { return "table"; }
  bool has_hinge_moments() const override { return moments_.has_value(); }
  ForceSample evaluate_with_hinge_moments(double theta_deg, double alpha_b, double alpha_t) const override;
  bool model_hash_matches() const { return hash_ok_; }
  const std::string& model_sha256() const { return model_sha256_; }

 private:
  // evaluate() at a θ already located on the table's θ axis.
  ForceSample forces_at(const AxisPoint& theta, double theta_deg, double alpha_b, double alpha_t) const;

  BicubicSurface biceps_;
  BicubicSurface triceps_;
  std::optional<std::array<BicubicSurface, 2>> moments_;  // biceps, triceps hinge moments; none without the data
  LeverArms levers_;
  std::string model_sha256_;
  bool hash_ok_ = true;
};

}  // namespace elbow::eq
