// The shipped default table (data/elbow_table.h5): it was made by `elbow tabulate` from the
// shipped model, every node converged, and a few of its nodes solved again live on the default
// mesh give the stored values.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/domain.hpp"
#include "equilibrium/table_file.hpp"
#include "model/model_config.hpp"
#include "model/muscle_model.hpp"
#include "model/validate_model.hpp"

using namespace elbow::model;

namespace {

const std::string kTable = std::string(ELBOW_SOURCE_DIR) + "/data/elbow_table.h5";

Eigen::Index node(const std::vector<double>& axis, double v) {
  for (std::size_t i = 0; i < axis.size(); ++i)
    if (std::abs(axis[i] - v) < 1e-9) return Eigen::Index(i);
  ADD_FAILURE() << v << " is not a node";
  return 0;
}

}  // namespace

TEST(DefaultTable, WasMadeFromTheShippedModelOnThePapersGrid) {
  ASSERT_TRUE(std::filesystem::exists(kTable)) << kTable;
  const elbow::eq::ForceTable t = elbow::eq::read_table(kTable);
  const LoadedModel model = load_model_config(default_model_path());
  EXPECT_EQ(t.model_sha256, model.sha256) << "data/elbow_table.h5 is stale: re-run scripts/make_default_table.sh";
  ASSERT_EQ(t.theta_deg.size(), 141u);
  EXPECT_EQ(t.theta_deg.front(), 10.0);
  EXPECT_EQ(t.theta_deg.back(), 150.0);
  for (const auto* m : {&t.biceps, &t.triceps}) {
    ASSERT_EQ(m->alpha.size(), 11u);
    EXPECT_EQ(m->converged.size(), 141 * 11);
    // The optional datasets the tabulator can fill without fields are there.
    EXPECT_EQ(m->contact_force_N.size(), 141 * 11);
    EXPECT_EQ(m->hinge_moment_Nmm.size(), 141 * 11);
    EXPECT_EQ(m->reaction_N.rows(), 141 * 11);
    EXPECT_TRUE(m->fibre_stretch.empty());  // kept small: no fields
    // Every node was also solved without contact (paper Fig. 10), and every one converged.
    ASSERT_EQ(m->converged_no_contact.size(), 141 * 11);
    EXPECT_EQ(m->converged_no_contact.cast<int>().sum(), 141 * 11);
  }
  // With contact every node converges too (the tabulator's retries, docs/tabulate.md): a failure
  // anywhere is a regression.
  EXPECT_EQ(t.biceps.converged.cast<int>().sum(), 141 * 11);
  EXPECT_EQ(t.triceps.converged.cast<int>().sum(), 141 * 11);
  EXPECT_EQ(t.lever_arms.theta_deg.size(), 141u);
  // Warm-start states for live solves at θ = 10°, 20°, …, 150° × α = 0, 0.2, …, 1 (docs/tabulate.md),
  // each as long as the model's state.
  for (int k = 0; k < 2; ++k) {
    const auto& m = k == 0 ? t.biceps : t.triceps;
    ASSERT_EQ(m.warm_state_node.rows(), 15 * 6);
    for (Eigen::Index r = 0; r < 15 * 6; ++r) {
      EXPECT_EQ(m.warm_state_node(r, 0), 10 * (r / 6)) << r;  // θ = 10°, 20°, … (1° grid from 10°)
      EXPECT_EQ(m.warm_state_node(r, 1), 2 * (r % 6)) << r;   // α = 0, 0.2, … (0.1 grid)
    }
    const MuscleModel fe(model.config, elbow::kMuscleNames[std::size_t(k)]);
    EXPECT_EQ(std::size_t(m.warm_state_size), std::size_t(fe.solver().state().size()));
  }
}

// Three nodes from different segments and α, each solved cold from the stress-free state by
// MuscleModel's own continuation (another path than the tabulator's chains): the same
// equilibrium to solver precision.
TEST(DefaultTable, NodesSolvedLiveMatchTheStoredForces) {
  ASSERT_TRUE(std::filesystem::exists(kTable)) << kTable;
  const elbow::eq::ForceTable t = elbow::eq::read_table(kTable);
  const LoadedModel model = load_model_config(default_model_path());
  struct Node {
    const char* muscle;
    double theta_deg, alpha;
  };
  for (const Node& n : {Node{"triceps", 70.0, 0.3}, Node{"biceps", 70.0, 0.9}, Node{"triceps", 35.0, 1.0}}) {
    const elbow::eq::MuscleTable& m = std::string(n.muscle) == "biceps" ? t.biceps : t.triceps;
    const Eigen::Index i = node(t.theta_deg, n.theta_deg), j = node(m.alpha, n.alpha);
    ASSERT_EQ(m.converged(i, j), 1) << n.muscle << " " << n.theta_deg << " " << n.alpha;
    MuscleModel live(model.config, n.muscle);
    const MuscleState s = live.solve(n.theta_deg, n.alpha);
    ASSERT_TRUE(s.converged) << s.failure;
    EXPECT_NEAR(m.force_N(i, j), s.force_N, 1e-6 * s.force_N) << n.muscle << " " << n.theta_deg << " " << n.alpha;
    EXPECT_NEAR(m.hinge_moment_Nmm(i, j), s.hinge_moment_Nmm, 1e-6 * std::abs(s.hinge_moment_Nmm) + 1e-3);
    EXPECT_NEAR(m.contact_force_N(i, j), s.contact_force_N, 1e-6 * s.force_N + 1e-6);
  }
}
