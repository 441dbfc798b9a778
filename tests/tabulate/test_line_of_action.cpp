// Lines of action for the lever arms (model/line_of_action.hpp; a documented deviation from
// docs/model.md §2's straight line): the straight case is the old formula, a cylinder on the hinge axis
// gives its radius with the muscle's sign, the wrapped length is tangent + arc + tangent, the
// analytic lever arm is −dL/dθ of the path length, the path is checked over 10–150° when the
// model is parsed, and the shipped model stays close to the paper's polynomials (goal: 2 mm).
#include <array>
#include <cmath>
#include <utility>
#include <regex>

#include <gtest/gtest.h>

#include "common/errors.hpp"
#include "model/attachment_lever_arms.hpp"
#include "model/lever_arm_fit.hpp"
#include "model/line_of_action.hpp"
#include "tabulate/model_changes.hpp"
#include "model_text.hpp"
#include "model/validate_model.hpp"

using namespace elbow::model;

namespace {

constexpr double kTheta0 = 60.0;

// Biceps-like ends: origin high on the humerus, insertion on the forearm at θ₀.
MusclePath biceps_like() { return {Vec3(0.0, 24.0, 290.0), Vec3(0.0, 45.57, -17.07), {}}; }
MusclePath triceps_like() { return {Vec3(0.0, -14.0, 284.0), Vec3(0.0, -19.66, -14.05), {}}; }

// −dL/dθ by a central difference of the path length (θ in radians).
double lever_arm_by_difference(const MusclePath& p, double theta_deg) {
  const double h = 1e-4;  // degrees
  const double lp = evaluate_path(p, kTheta0, theta_deg + h).length_mm;
  const double lm = evaluate_path(p, kTheta0, theta_deg - h).length_mm;
  return -(lp - lm) / (2.0 * h * M_PI / 180.0);
}

// The default model text without any [<muscle>.line_of_action] section, plus body as one for the biceps.
std::string with_biceps_line(const std::string& body) {
  std::string t = elbow::model::testing::default_text();
  for (const char* m : {"biceps", "triceps"}) t = remove_line_of_action(t, m);
  return t + "\n[biceps.line_of_action]\n" + body;
}

using elbow::model::testing::parse_error;

}  // namespace

TEST(LineOfAction, PathMissingTheCylinderIsTheStraightLine) {
  MusclePath p = biceps_like();
  const AttachmentPoints a{p.origin_mm, p.insertion_mm};
  p.line.wrap = WrapCylinder{{-80.0, 100.0}, 10.0};  // far posterior of every biceps line
  for (double th = 0.0; th <= 180.0; th += 2.5) {
    const PathState s = evaluate_path(p, kTheta0, th);
    ASSERT_TRUE(s.valid);
    EXPECT_FALSE(s.wrapped) << th;
    EXPECT_NEAR(s.lever_arm_mm, tendon_excursion_lever_arm_mm(a, kTheta0, th), 1e-12) << th;
    EXPECT_NEAR(s.length_mm, (Eigen::AngleAxisd((th - kTheta0) * M_PI / 180, Vec3::UnitX()) * p.insertion_mm - p.origin_mm).norm(),
                1e-12);
  }
}

TEST(LineOfAction, CylinderOnTheHingeAxisGivesItsRadiusWhereWrapped) {
  // Radii below each insertion's distance from the axis (biceps 49 mm, triceps 24 mm).
  for (const auto& [p0, radii] : {std::pair{biceps_like(), std::array{36.0, 44.0}}, std::pair{triceps_like(), std::array{18.0, 22.0}}}) {
    for (const double r : radii) {
      MusclePath p = p0;
      p.line.wrap = WrapCylinder{{0.0, 0.0}, r};
      int wrapped = 0;
      for (double th = 0.0; th <= 180.0; th += 1.0) {
        const PathState s = evaluate_path(p, kTheta0, th);
        ASSERT_TRUE(s.valid);
        if (!s.wrapped) continue;
        ++wrapped;
        // Wrapping keeps the moment's side: +r where the straight line passes anterior of the axis
        // (flexing), −r where it passes posterior. The biceps path is anterior throughout; the
        // triceps-like one, its origin almost straight above the axis, is posterior up to ~117°
        // and passes the axis there (the side flip of line_of_action.hpp).
        const double straight = tendon_excursion_lever_arm_mm({p.origin_mm, p.insertion_mm}, kTheta0, th);
        EXPECT_NEAR(s.lever_arm_mm, straight > 0.0 ? r : -r, 1e-9) << "r " << r << " theta " << th;
        if (p0.insertion_mm.y() > 0.0) {
          EXPECT_NEAR(s.lever_arm_mm, r, 1e-9) << "biceps-like, theta " << th;
        } else if (th <= 110.0) {
          EXPECT_NEAR(s.lever_arm_mm, -r, 1e-9) << "triceps-like, theta " << th;
        }
      }
      EXPECT_GT(wrapped, 20) << "r " << r;
    }
  }
}

TEST(LineOfAction, WrappedLengthIsTangentPlusArcPlusTangent) {
  // Both ends at distance d from a cylinder of radius r on the hinge axis: L = 2√(d² − r²) + r·arc,
  // arc = (angle between the ends) − 2 acos(r/d); with an x offset the middle is a helix √(s² + Δx²).
  const double d = 40.0, r = 25.0;
  for (const double dx : {0.0, 7.0}) {
    // Origin straight above the axis; insertion 150° round from it at θ₀ (the angle shrinks as θ grows).
    MusclePath p{Vec3(0.0, 0.0, d), Vec3(dx, d * std::cos(-M_PI / 3), d * std::sin(-M_PI / 3)), {}};
    p.line.wrap = WrapCylinder{{0.0, 0.0}, r};
    int wrapped = 0;
    for (double th = 10.0; th <= 150.0; th += 2.5) {
      if (th == 30.0) continue;  // the ends are diametrically opposite: either side is shortest
      const PathState s = evaluate_path(p, kTheta0, th);
      ASSERT_TRUE(s.valid);
      const Vec3 P = Eigen::AngleAxisd((th - kTheta0) * M_PI / 180.0, Vec3::UnitX()) * p.insertion_mm;
      const double between = std::acos(P.tail<2>().dot(p.origin_mm.tail<2>()) / (d * d));  // in [0, π]
      const double arc = between - 2.0 * std::acos(r / d);
      if (arc <= 0.0) {
        EXPECT_FALSE(s.wrapped) << th;
        continue;
      }
      ++wrapped;
      ASSERT_TRUE(s.wrapped) << th;
      EXPECT_NEAR(s.wrap_angle_rad, arc, 1e-12) << th;
      EXPECT_NEAR(s.length_mm, std::hypot(2.0 * std::sqrt(d * d - r * r) + r * arc, dx), 1e-10) << th;
    }
    EXPECT_GT(wrapped, 10);
  }
}

TEST(LineOfAction, AnalyticLeverArmIsMinusTheLengthDerivative) {
  std::vector<MusclePath> paths;
  for (MusclePath p : {biceps_like(), triceps_like()}) {
    paths.push_back(p);  // straight
    p.line.wrap = WrapCylinder{{3.0, -2.0}, 18.0};
    paths.push_back(p);  // wrapped over part of the range
    p.line.humerus_via_mm = Vec3(4.0, p.origin_mm.y() * 1.5, 120.0);
    p.line.forearm_via_mm = Vec3(-6.0, p.insertion_mm.y() * 1.2, p.insertion_mm.z() * 1.3);
    paths.push_back(p);  // via points with x offsets: a helix on the cylinder
  }
  int n_wrapped = 0, n_straight = 0, n_transitions = 0;
  for (const MusclePath& p : paths) {
    bool was_wrapped = evaluate_path(p, kTheta0, 0.0).wrapped;
    for (double th = 0.5; th <= 179.5; th += 0.5) {
      const PathState s = evaluate_path(p, kTheta0, th);
      ASSERT_TRUE(s.valid);
      (s.wrapped ? n_wrapped : n_straight)++;
      EXPECT_NEAR(s.lever_arm_mm, lever_arm_by_difference(p, th), 1e-6 * std::max(1.0, std::abs(s.lever_arm_mm))) << th;
      if (s.wrapped == was_wrapped) continue;
      // Bisect the transition and check the derivative right at it and either side.
      double lo = th - 0.5, hi = th;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (evaluate_path(p, kTheta0, mid).wrapped == was_wrapped ? lo : hi) = mid;
      }
      ++n_transitions;
      for (const double t : {lo - 1e-3, lo, hi, hi + 1e-3}) {
        const double l = evaluate_path(p, kTheta0, t).lever_arm_mm;
        EXPECT_NEAR(l, lever_arm_by_difference(p, t), 1e-6 * std::max(1.0, std::abs(l))) << "transition at " << t;
      }
      // The path is C¹ there: no jump in length or lever arm (lo and hi are ~1e-16° apart).
      EXPECT_NEAR(evaluate_path(p, kTheta0, lo).length_mm, evaluate_path(p, kTheta0, hi).length_mm, 1e-9);
      EXPECT_NEAR(evaluate_path(p, kTheta0, lo).lever_arm_mm, evaluate_path(p, kTheta0, hi).lever_arm_mm, 1e-6);
      was_wrapped = s.wrapped;
    }
  }
  EXPECT_GT(n_wrapped, 100);
  EXPECT_GT(n_straight, 100);
  EXPECT_GE(n_transitions, 2);
}

TEST(LineOfAction, ForearmPointInsideTheCylinderIsInvalid) {
  MusclePath p = biceps_like();
  p.line.wrap = WrapCylinder{{p.insertion_mm.y(), p.insertion_mm.z()}, 5.0};
  EXPECT_FALSE(evaluate_path(p, kTheta0, kTheta0).valid);
  EXPECT_THROW(path_lever_arm_mm(p, "biceps", kTheta0, kTheta0), elbow::InputError);
}

TEST(LineOfAction, ConfigKeysAreParsedAndHashed) {
  const std::string body = "humerus_via_mm = [0.0, 20.0, 150.0]\nwrap_centre_mm = [5.0, 2.0]\nwrap_radius_mm = 12.5\n"
                           "forearm_via_mm = [0.0, 30.0, -30.0]\n";
  const LoadedModel m = parse_model_config(with_biceps_line(body), "a.toml");
  ASSERT_TRUE(m.config.biceps.line_of_action);
  EXPECT_FALSE(m.config.triceps.line_of_action);
  const LineOfAction& l = *m.config.biceps.line_of_action;
  EXPECT_EQ(*l.humerus_via_mm, Vec3(0.0, 20.0, 150.0));
  EXPECT_EQ(l.wrap->centre_mm, Eigen::Vector2d(5.0, 2.0));
  EXPECT_DOUBLE_EQ(l.wrap->radius_mm, 12.5);
  EXPECT_EQ(*l.forearm_via_mm, Vec3(0.0, 30.0, -30.0));
  const LoadedModel other =
      parse_model_config(with_biceps_line(std::regex_replace(body, std::regex("12.5"), "12.6")), "b.toml");
  EXPECT_NE(other.sha256, m.sha256);
  // Only lever arms change: no muscle's FE forces need recomputing.
  const ModelChanges ch = compare_models(m, other);
  EXPECT_FALSE(ch.shared);
  EXPECT_FALSE(ch.muscle[0]);
  EXPECT_FALSE(ch.muscle[1]);
  // Every key is optional: an empty table is the straight line.
  EXPECT_TRUE(parse_model_config(with_biceps_line(""), "c.toml").config.biceps.line_of_action);
}

TEST(LineOfAction, ConfigErrorsNameTheKey) {
  const auto has = [](const std::string& body, const std::string& what) {
    const std::string e = parse_error(with_biceps_line(body));
    EXPECT_NE(e.find(what), std::string::npos) << "got '" << e << "' for:\n" << body;
  };
  has("wrap_radius = 10.0\n", "[biceps.line_of_action] unknown key 'wrap_radius'");
  has("wrap_radius_mm = 10.0\n", "key 'wrap_centre_mm': missing");
  has("wrap_centre_mm = [0.0, 0.0]\n", "key 'wrap_radius_mm': missing");
  has("wrap_centre_mm = [0.0, 0.0]\nwrap_radius_mm = \"big\"\n", "key 'wrap_radius_mm': expected a number");
  has("wrap_centre_mm = [0.0, 0.0]\nwrap_radius_mm = 0.1\n", "key 'wrap_radius_mm': must be a finite number in");
  has("wrap_centre_mm = [0.0, 0.0, 1.0]\nwrap_radius_mm = 10.0\n", "key 'wrap_centre_mm': expected an array of 2");
  has("wrap_centre_mm = [0.0, 500.0]\nwrap_radius_mm = 10.0\n", "key 'wrap_centre_mm': must be a finite number in");
  has("humerus_via_mm = [0.0, 1.0]\n", "key 'humerus_via_mm': expected an array of 3");
  has("forearm_via_mm = 3.0\n", "key 'forearm_via_mm': expected an array of 3");
  has("humerus_via_mm = [0.0, 1.0, 2.0]\nwrap_centre_mm = [0.0, 0.0]\nwrap_radius_mm = 10.0\n",
      "key 'humerus_via_mm': lies inside the wrap cylinder");
  has("wrap_centre_mm = [30.0, -30.0]\nwrap_radius_mm = 10.0\nforearm_via_mm = [0.0, 32.0, -28.0]\n",
      "key 'forearm_via_mm': enters the wrap cylinder (deepest at theta = 56.");
  // Clear at θ₀ = 60° but swept into the cylinder later: the forearm via at radius 40 mm, angle
  // −45° at θ₀, passes angle 0 (the cylinder's direction) at θ = 105°.
  has("wrap_centre_mm = [40.0, 0.0]\nwrap_radius_mm = 5.0\nforearm_via_mm = [0.0, 28.2842712, -28.2842712]\n",
      "key 'forearm_via_mm': enters the wrap cylinder (deepest at theta = 105.00 deg, theta 10..150 deg)");
  // Coincident consecutive points: the forearm via meets the humerus via at θ₀ (0/0 lever arm).
  has("humerus_via_mm = [0.0, 30.0, -30.0]\nforearm_via_mm = [0.0, 30.0, -30.0]\n",
      "key 'forearm_via_mm': meets the humerus via point (at theta = 60.00 deg");
  EXPECT_NE(parse_error(std::regex_replace(with_biceps_line(""), std::regex("\\[biceps\\.line_of_action\\]"),
                                        "[biceps.line_of_actoin]")).find("unknown key 'line_of_actoin'"),
            std::string::npos);
}

TEST(LineOfAction, WrittenSectionReadsBackAndReplacesTheOldOne) {
  LineOfAction l;
  l.humerus_via_mm = Vec3(0.0, 21.25, 140.5);
  l.wrap = WrapCylinder{{4.5, -3.25}, 17.75};
  l.forearm_via_mm = Vec3(0.0, 35.5, -22.0);
  const std::string once = write_line_of_action_into(with_biceps_line("wrap_centre_mm = [0.0, 0.0]\nwrap_radius_mm = 9.0\n"),
                                                     "triceps", l);
  std::string twice = write_line_of_action_into(once, "triceps", l);
  EXPECT_EQ(twice, once);  // replaced in place, not appended again
  twice = write_line_of_action_into(twice, "biceps", l);
  const LoadedModel m = parse_model_config(twice, "w.toml");
  for (const MuscleConfig* c : {&m.config.biceps, &m.config.triceps}) {
    ASSERT_TRUE(c->line_of_action);
    EXPECT_EQ(*c->line_of_action->humerus_via_mm, *l.humerus_via_mm);
    EXPECT_EQ(c->line_of_action->wrap->centre_mm, l.wrap->centre_mm);
    EXPECT_EQ(c->line_of_action->wrap->radius_mm, l.wrap->radius_mm);
    EXPECT_EQ(*c->line_of_action->forearm_via_mm, *l.forearm_via_mm);
  }
}

TEST(LineOfAction, CoincidentPathPointsAreRejected) {
  const LoadedModel base = parse_model_config(with_biceps_line(""), "c.toml");
  const MusclePath ends = muscle_path(base.config.biceps);
  const auto text = [](const Vec3& p) {
    return "[" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) + "]";
  };
  // std::to_string keeps 6 decimals: within kCoincidentMm of the centroids.
  EXPECT_NE(parse_error(with_biceps_line("humerus_via_mm = " + text(ends.origin_mm) + "\n"))
                .find("key 'humerus_via_mm': coincides with the origin centroid"),
            std::string::npos);
  EXPECT_NE(parse_error(with_biceps_line("forearm_via_mm = " + text(ends.insertion_mm) + "\n"))
                .find("key 'forearm_via_mm': coincides with the insertion centroid"),
            std::string::npos);
  // evaluate_path itself reports the 0/0 instead of a NaN lever arm.
  MusclePath p = biceps_like();
  p.line.humerus_via_mm = Vec3(0.0, 30.0, -30.0);
  p.line.forearm_via_mm = Vec3(0.0, 30.0, -30.0);
  EXPECT_FALSE(evaluate_path(p, kTheta0, kTheta0).valid);
}

TEST(LineOfAction, ClearanceOverTheRangeIsExact) {
  // min_axis_distance_mm against a 0.01° scan, for points and axes in every quadrant.
  int n = 0;
  for (const Vec3& q : {Vec3(0.0, 30.0, -20.0), Vec3(3.0, -18.0, -25.0), Vec3(0.0, -5.0, 40.0), Vec3(0.0, 12.0, 0.5)})
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(6.0, -2.0), Eigen::Vector2d(-8.0, 1.0), Eigen::Vector2d(0.0, 0.0),
                                     Eigen::Vector2d(20.0, 20.0)}) {
      double at;
      const double exact = min_axis_distance_mm(q, c, kTheta0, 10.0, 150.0, &at);
      double scanned = std::numeric_limits<double>::infinity();
      for (double th = 10.0; th <= 150.0 + 1e-9; th += 0.01) {
        const Vec3 p = Eigen::AngleAxisd((th - kTheta0) * M_PI / 180.0, Vec3::UnitX()) * q;
        scanned = std::min(scanned, (p.tail<2>() - c).norm());
      }
      EXPECT_LE(exact, scanned + 1e-9);
      EXPECT_NEAR(exact, scanned, 1e-6 * q.norm());  // the scan's 0.01° step misses at most ρ(1 − cos 0.005°)
      const Vec3 p = Eigen::AngleAxisd((at - kTheta0) * M_PI / 180.0, Vec3::UnitX()) * q;
      EXPECT_NEAR((p.tail<2>() - c).norm(), exact, 1e-9);
      EXPECT_GE(at, 10.0);
      EXPECT_LE(at, 150.0);
      ++n;
    }
  EXPECT_EQ(n, 16);
}

TEST(LineOfAction, ShippedModelKeepsHalfAMillimetreOffTheCylinder) {
  // The fit's constraint: every forearm point of the path (via point, insertion) ≥ 0.5 mm from the
  // wrap cylinder over 10–150°, exactly and on a 0.25° scan.
  const LoadedModel m = load_model_config(default_model_path());
  for (const std::string muscle : {"biceps", "triceps"}) {
    const MusclePath p = muscle_path(m.config.muscle(muscle));
    ASSERT_TRUE(p.line.wrap) << muscle;
    EXPECT_GE(min_cylinder_clearance_mm(p, m.config.reference_angle_deg, 10.0, 150.0), 0.5) << muscle;
    const WrapCylinder& w = *p.line.wrap;
    for (double th = 10.0; th <= 150.0; th += 0.25) {
      const Eigen::AngleAxisd turn((th - m.config.reference_angle_deg) * M_PI / 180.0, Vec3::UnitX());
      for (const Vec3& q : {*p.line.forearm_via_mm, p.insertion_mm})
        EXPECT_GE(((turn * q).tail<2>() - w.centre_mm).norm() - w.radius_mm, 0.5) << muscle << " theta " << th;
    }
  }
}

TEST(LineOfAction, ShippedModelMeetsThePapersPolynomialsWithinTwoMillimetres) {
  const LoadedModel m = load_model_config(default_model_path());
  std::vector<double> theta;
  for (int t = 10; t <= 150; ++t) theta.push_back(t);
  const elbow::eq::LeverArmTable mine = model_lever_arms(m.config, theta);
  double worst_b = 0.0, worst_t = 0.0;
  for (std::size_t i = 0; i < theta.size(); ++i) {
    worst_b = std::max(worst_b, std::abs(mine.biceps_mm[i] - paper_lever_arm_mm("biceps", theta[i])));
    worst_t = std::max(worst_t, std::abs(mine.triceps_mm[i] - paper_lever_arm_mm("triceps", theta[i])));
  }
  // The goal (docs/calibration.md) is 2 mm; the shipped fit gives 1.231 mm / 1.853 mm, so the
  // limits are ~10 % above it (triceps: the goal itself, 8 % above) and catch a drift of the values.
  EXPECT_LE(worst_b, 1.35);
  EXPECT_LE(worst_t, 2.0);
  RecordProperty("max_error_biceps_mm", std::to_string(worst_b));
  RecordProperty("max_error_triceps_mm", std::to_string(worst_t));
}
