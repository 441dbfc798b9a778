// Coarse-mesh solves of both muscles at one state: converged, forces of the right sign
// and plausible size, and the continuation reaches the requested (θ, α).
#include <algorithm>

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.hpp"
#include "model/muscle_model.hpp"
#include "model/vtu_output.hpp"
#include "model/validate_model.hpp"

using namespace elbow::model;

namespace {

ModelConfig coarse_model() {
  ModelConfig c = load_model_config(default_model_path()).config;
  // tests/coarse_model_text.hpp's mesh: odd across (two heads with fat between), one element
  // per tendon and transition segment along, two before the belly and two in it.
  for (MuscleConfig* m : {&c.biceps, &c.triceps}) {
    m->geometry.cells = {3, 1, 8};
    m->geometry.cells_along_zones = {1, 1, 2, 2, 1, 1};
  }
  return c;
}

}  // namespace

TEST(MuscleModel, CoarseBicepsAndTricepsSolveAtSeventyDegrees) {
  const ModelConfig config = coarse_model();
  MuscleModel biceps(config, "biceps");
  const MuscleState b = biceps.solve(70.0, 0.8858);
  ASSERT_TRUE(b.converged) << b.failure;
  EXPECT_DOUBLE_EQ(biceps.theta_deg(), 70.0);
  // A flexor: positive moment about +e_x (docs/model.md §1); its force points from the
  // insertion towards the origin (up the arm).
  EXPECT_GT(b.hinge_moment_Nmm, 0.0);
  EXPECT_GT(b.reaction_N[2], 0.0);
  EXPECT_GT(b.force_N, 20.0);
  EXPECT_LT(b.force_N, 2000.0);
  // Moment arm of the force about the hinge between 5 and 80 mm.
  EXPECT_GT(b.hinge_moment_Nmm / b.force_N, 5.0);
  EXPECT_LT(b.hinge_moment_Nmm / b.force_N, 80.0);

  MuscleModel triceps(config, "triceps");
  const MuscleState t = triceps.solve(70.0, 0.29);
  ASSERT_TRUE(t.converged) << t.failure;
  EXPECT_LT(t.hinge_moment_Nmm, 0.0);  // an extensor
  EXPECT_GT(t.force_N, 20.0);
  EXPECT_LT(t.force_N, 2000.0);
  // More activation, more force (same angle, continued from the solved state).
  const MuscleState t2 = triceps.solve(70.0, 0.6);
  ASSERT_TRUE(t2.converged) << t2.failure;
  EXPECT_GT(t2.force_N, t.force_N);
  EXPECT_EQ(t2.fibre_stretch.size(), std::size_t(24 * 27));
}

// docs/model.md §5: from a passive state to an active one at another θ the solve stretches the
// passive muscle first and activates it there, the same steps as the two solves one after the
// other (bit for bit), not the straight line in (θ, α).
TEST(MuscleModel, APassiveMuscleIsStretchedFirstThenActivated) {
  const ModelConfig config = coarse_model();
  MuscleModel at_once(config, "biceps"), in_turn(config, "biceps");
  const MuscleState a = at_once.solve(90.0, 0.6);
  const MuscleState passive = in_turn.solve(90.0, 0.0);
  const MuscleState b = in_turn.solve(90.0, 0.6);
  ASSERT_TRUE(a.converged && passive.converged && b.converged) << a.failure << passive.failure << b.failure;
  EXPECT_EQ(a.force_N, b.force_N);
  EXPECT_EQ(a.hinge_moment_Nmm, b.hinge_moment_Nmm);
  EXPECT_EQ(a.newton_iterations, passive.newton_iterations + b.newton_iterations);
  EXPECT_EQ(a.load_steps, passive.load_steps + b.load_steps);
  EXPECT_EQ(at_once.solver().state(), in_turn.solver().state());
}

// docs/model.md §4: each muscle is meshed stress-free at its own θ_s. Walked from there to θ₀ it is
// stretched and pulls; walked back to θ_s it carries nothing again (an elastic body returns to
// its stress-free state), and its fibres have exactly the slack λ_s there.
TEST(MuscleModel, StressFreeAtThetaSAndPullingAtThetaZero) {
  const ModelConfig config = coarse_model();
  for (const char* name : {"biceps", "triceps"}) {
    MuscleModel m(config, name);
    const double theta_s = m.stress_free_angle_deg();
    EXPECT_DOUBLE_EQ(m.theta_deg(), theta_s) << name;
    const MuscleState at_theta0 = m.solve(config.reference_angle_deg, 0.0);
    ASSERT_TRUE(at_theta0.converged) << name << ": " << at_theta0.failure;
    EXPECT_GT(at_theta0.force_N, 10.0) << name;
    EXPECT_GT(at_theta0.mean_fibre_stretch_muscle, config.muscle(name).material.fibre_slack_M) << name;
    const MuscleState back = m.solve(theta_s, 0.0);
    ASSERT_TRUE(back.converged) << name << ": " << back.failure;
    EXPECT_LT(back.force_N, 1e-6) << name;
    EXPECT_NEAR(back.mean_fibre_stretch_muscle, config.muscle(name).material.fibre_slack_M, 1e-8) << name;
  }
}

TEST(MuscleModel, RejectsStatesOutsideTheRange) {
  const ModelConfig config = coarse_model();
  MuscleModel m(config, "biceps");
  EXPECT_THROW(m.solve(5.0, 0.5), elbow::InputError);
  EXPECT_THROW(m.solve(70.0, 1.5), elbow::InputError);
  EXPECT_THROW(m.solve(std::nan(""), 0.5), elbow::InputError);
  EXPECT_THROW(MuscleModel(config, "deltoid"), elbow::InputError);
}

// A restart at a state that is not an equilibrium there must not leave the model claiming
// one: before the fix, solve() at the restart's own (θ, α) had nothing to do and returned
// converged = true for the unconverged state.
TEST(MuscleModel, FailedRestartIsNotAConvergedState) {
  const ModelConfig config = coarse_model();
  MuscleModel m(config, "biceps");
  const MuscleState ref = m.solve(config.reference_angle_deg, 0.0);
  ASSERT_TRUE(ref.converged) << ref.failure;
  const Eigen::VectorXd U = m.solver().state();
  // The reference state presented as the state at 100°: its insertion is 40° away.
  EXPECT_FALSE(m.restart_at(U, 100.0, 0.5));
  const MuscleState s = m.solve(100.0, 0.5);
  EXPECT_FALSE(s.converged);
  EXPECT_FALSE(s.failure.empty());
  EXPECT_TRUE(std::isnan(s.force_N));
  // A good restart makes it usable again.
  ASSERT_TRUE(m.restart_at(U, config.reference_angle_deg, 0.0));
  const MuscleState again = m.solve(62.0, 0.1);
  EXPECT_TRUE(again.converged) << again.failure;
}

// docs/model.md §6/§8: the triceps wraps the distal humerus in flexion; the biceps is clear of
// the bone at 90°. Contact off gives no contact force and a different muscle force.
TEST(MuscleModel, TricepsWrapsTheHumerusInFlexionBicepsIsFreeAtNinety) {
  const ModelConfig config = coarse_model();
  MuscleModel triceps(config, "triceps");
  const MuscleState t = triceps.solve(150.0, 1.0);
  ASSERT_TRUE(t.converged) << t.failure;
  EXPECT_GT(t.contact_force_N, 0.1 * t.force_N);
  EXPECT_GE(t.contact_normal_integral_N, t.contact_force_N * (1.0 - 1e-12));  // |∫t| ≤ ∫|t|
  EXPECT_LT(t.max_penetration_mm, 1.0);
  // Global balance of the free muscle: origin + insertion reactions + contact = 0, so the
  // contact resultant closes the two support forces (checked through the solver).
  const elbow::fe::StaticSolver& s = triceps.solver();
  const Vec3 balance = s.reaction_N(triceps.mesh().origin_nodes) + s.reaction_N(triceps.mesh().insertion_nodes) +
                       s.contact_force_N();
  EXPECT_LT(balance.norm(), 1e-6 * t.force_N);

  // The VTU's nodal contact pressure shows where the muscle touches, and only there.
  const std::vector<double> pressure = nodal_contact_pressure_MPa(s);
  EXPECT_GT(*std::max_element(pressure.begin(), pressure.end()), 0.0);
  EXPECT_GT(std::count(pressure.begin(), pressure.end(), 0.0), 0);

  MuscleModel free_triceps(config, "triceps", false);
  const MuscleState tf = free_triceps.solve(150.0, 1.0);
  ASSERT_TRUE(tf.converged) << tf.failure;
  EXPECT_EQ(tf.contact_force_N, 0.0);
  const std::vector<double> no_pressure = nodal_contact_pressure_MPa(free_triceps.solver());
  EXPECT_EQ(*std::max_element(no_pressure.begin(), no_pressure.end()), 0.0);
  EXPECT_GT(std::abs(tf.force_N - t.force_N), 1e-3 * t.force_N);

  MuscleModel biceps(config, "biceps");
  const MuscleState b = biceps.solve(90.0, 1.0);
  ASSERT_TRUE(b.converged) << b.failure;
  EXPECT_LT(b.contact_force_N, 1e-3 * b.force_N);
}

TEST(MuscleModel, AMeshThatStartsInsideTheHumerusIsAGeometryError) {
  ModelConfig config = coarse_model();
  // An earlier calibrated triceps path: its anterior face lay up to 2.4 mm inside the shaft at θ₀.
  config.triceps.geometry.origin_mm = Vec3(0.0, -14.0, 284.0);
  config.triceps.geometry.belly_control_mm = Vec3(0.0, -42.0, 120.0);
  try {
    MuscleModel m(config, "triceps");
    FAIL() << "a triceps 2.4 mm inside the humerus was accepted";
  } catch (const elbow::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inside the humerus"), std::string::npos) << e.what();
  }
  // Without contact the bone plays no part, so the same geometry is a valid body.
  EXPECT_NO_THROW(MuscleModel(config, "triceps", false));
  // The shipped paths are clear of it.
  EXPECT_NO_THROW(MuscleModel(coarse_model(), "triceps"));
  EXPECT_NO_THROW(MuscleModel(coarse_model(), "biceps"));
}
