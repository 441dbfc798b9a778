// Lines of action for the lever arms (tabulate/line_of_action.hpp, MODEL.md §2): the straight
// case is the old formula, a cylinder on the hinge axis gives its radius, the analytic lever arm
// is −dL/dθ of the path length, the new keys are validated, and the shipped model meets the
// paper's polynomials within 2 mm.
#include <array>
#include <cmath>
#include <utility>
#include <regex>

#include <gtest/gtest.h>

#include "fe_core/errors.hpp"
#include "tabulate/attachment_lever_arms.hpp"
#include "tabulate/lever_arm_fit.hpp"
#include "tabulate/line_of_action.hpp"
#include "tabulate/model_changes.hpp"
#include "model_text.hpp"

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
  for (const std::string m : {"biceps", "triceps"}) {
    const std::size_t at = t.find("[" + m + ".line_of_action]");
    if (at == std::string::npos) continue;
    const std::size_t end = t.find("\n[", at);
    t.erase(at, end == std::string::npos ? std::string::npos : end + 1 - at);
  }
  return t + "\n[biceps.line_of_action]\n" + body;
}

std::string error_of(const std::string& text) {
  try {
    parse_model_config(text, "test.toml");
  } catch (const elbow::InputError& e) {
    return e.what();
  }
  return "";
}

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
        EXPECT_NEAR(std::abs(s.lever_arm_mm), r, 1e-9) << "r " << r << " theta " << th;
      }
      EXPECT_GT(wrapped, 20) << "r " << r;
    }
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
      // The path is C¹ there: no jump in length or lever arm.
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
    const std::string e = error_of(with_biceps_line(body));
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
      "key 'forearm_via_mm': lies inside the wrap cylinder at theta_0");
  EXPECT_NE(error_of(std::regex_replace(with_biceps_line(""), std::regex("\\[biceps\\.line_of_action\\]"),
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
  EXPECT_LE(worst_b, 2.0);
  EXPECT_LE(worst_t, 2.0);
  RecordProperty("max_error_biceps_mm", std::to_string(worst_b));
  RecordProperty("max_error_triceps_mm", std::to_string(worst_t));
}
