// Rigid bones: signed-distance value, gradient and Hessian against central differences near
// every piece and in the blends, |∇φ| ≈ 1 near the surface, signs at known points, and
// parameter validation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "fe_core/bone.hpp"
#include "common/errors.hpp"

using namespace elbow::fe;

namespace {

struct DerivativeErrors {
  double grad = 0.0, hess = 0.0;  // largest relative errors over the points
};

// Relative errors of ∇φ (vs central differences of φ) and H (vs central differences of ∇φ).
// H is compared relative to max(‖H‖, 1e-2 /mm) because it vanishes on flat parts.
DerivativeErrors derivative_errors(const RigidBone& bone, const std::vector<Vec3>& points) {
  DerivativeErrors err;
  const double h = 1e-5;
  for (const Vec3& x : points) {
    const SdfSample s = bone.evaluate(x);
    Vec3 fd_grad;
    Mat3 fd_hess;
    for (int j = 0; j < 3; ++j) {
      Vec3 e = Vec3::Zero();
      e[j] = h;
      const SdfSample sp = bone.evaluate(x + e), sm = bone.evaluate(x - e);
      fd_grad[j] = (sp.phi - sm.phi) / (2 * h);
      fd_hess.col(j) = (sp.grad - sm.grad) / (2 * h);
    }
    err.grad = std::max(err.grad, (fd_grad - s.grad).norm() / s.grad.norm());
    err.hess = std::max(err.hess, (fd_hess - s.hess).norm() / std::max(s.hess.norm(), 1e-2));
    EXPECT_LT((s.hess - s.hess.transpose()).norm(), 1e-12 * std::max(1.0, s.hess.norm()));
  }
  return err;
}

// Points at cylindrical coordinates around an axis: ρ, angle and axial position drawn
// uniformly in the given ranges.
std::vector<Vec3> cylinder_shell(std::mt19937& rng, int n, const Vec3& centre, int axis, double rho0, double rho1,
                                 double ang0, double ang1, double s0, double s1) {
  std::uniform_real_distribution<double> ur(rho0, rho1), ua(ang0, ang1), us(s0, s1);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    const double rho = ur(rng), a = ua(rng);
    Vec3 p;
    p[axis] = us(rng);
    p[(axis + 1) % 3] = rho * std::cos(a);
    p[(axis + 2) % 3] = rho * std::sin(a);
    pts.push_back(centre + p);
  }
  return pts;
}

// Bisection for the surface along a ray from an inside point.
double surface_distance_along(const RigidBone& bone, const Vec3& inside, const Vec3& dir, double max_mm) {
  double a = 0.0, b = max_mm;
  for (int i = 0; i < 100; ++i) {
    const double m = 0.5 * (a + b);
    (bone.evaluate(inside + m * dir).phi < 0 ? a : b) = m;
  }
  return 0.5 * (a + b);
}

}  // namespace

TEST(Bone, PlaneAndCylinderAreExactDistances) {
  const PlaneBone plane(Vec3(1, 2, 3), Vec3(0, 0, 2));
  EXPECT_DOUBLE_EQ(plane.evaluate(Vec3(5, -7, 4.5)).phi, 1.5);
  EXPECT_DOUBLE_EQ(plane.evaluate(Vec3(5, -7, 2.0)).phi, -1.0);
  EXPECT_EQ(plane.evaluate(Vec3(0, 0, 0)).grad, Vec3(0, 0, 1));
  EXPECT_EQ(plane.evaluate(Vec3(0, 0, 0)).hess.norm(), 0.0);

  const CylinderBone cyl(Vec3(0, 5, -10), Vec3(3, 0, 0), 10.0);
  EXPECT_NEAR(cyl.evaluate(Vec3(77, 5, 1)).phi, 1.0, 1e-14);
  EXPECT_NEAR(cyl.evaluate(Vec3(-3, 5, -1)).phi, -1.0, 1e-14);
  EXPECT_NEAR(cyl.evaluate(Vec3(0, 5 + 6, -10 + 8)).phi, 0.0, 1e-14);
  // Curvature 1/ρ across the axis, none along it.
  const Mat3 H = cyl.evaluate(Vec3(0, 5, 2)).hess;
  EXPECT_NEAR(H(1, 1), 1.0 / 12.0, 1e-15);
  EXPECT_NEAR(H(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(H(2, 2), 0.0, 1e-15);

  std::mt19937 rng(5);
  const auto pts = cylinder_shell(rng, 200, Vec3(0, 5, -10), 0, 7, 13, 0, 2 * M_PI, -50, 50);
  const DerivativeErrors e = derivative_errors(cyl, pts);
  EXPECT_LT(e.grad, 1e-6);
  EXPECT_LT(e.hess, 1e-6);
  EXPECT_THROW(CylinderBone(Vec3::Zero(), Vec3::Zero(), 1.0), elbow::InputError);
  EXPECT_THROW(CylinderBone(Vec3::Zero(), Vec3::UnitX(), -1.0), elbow::InputError);
  EXPECT_THROW(PlaneBone(Vec3::Zero(), Vec3::Zero()), elbow::InputError);
}

TEST(Bone, SmoothMinMaxBoundsAndCompactSupport) {
  // Two planes meeting at a right angle: the blend lies within k/6 of the sharp min/max and
  // is exactly the sharp one once the pieces differ by k.
  const double k = 4.0;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-8, 8);
  double worst = 0.0;
  for (int i = 0; i < 400; ++i) {
    const Vec3 x(u(rng), u(rng), u(rng));
    const std::array<SdfSample, 2> p{SdfSample{x[1], Vec3::UnitY(), Mat3::Zero()},
                                     SdfSample{x[2], Vec3::UnitZ(), Mat3::Zero()}};
    const double lo = smooth_min(p, k).phi, hi = smooth_max(p, k).phi;
    const double m = std::min(x[1], x[2]), M = std::max(x[1], x[2]);
    EXPECT_LE(lo, m);
    EXPECT_GE(lo, m - k / 6.0 - 1e-14);
    EXPECT_GE(hi, M);
    EXPECT_LE(hi, M + k / 6.0 + 1e-14);
    if (std::abs(x[1] - x[2]) >= k) {
      EXPECT_EQ(lo, m);
      EXPECT_EQ(hi, M);
    }
    worst = std::max(worst, m - lo);
  }
  EXPECT_GT(worst, 0.9 * k / 6.0);  // the blend is really there
  // Derivatives of a curved pair across the whole band, including both band edges.
  const CylinderBone a(Vec3::Zero(), Vec3::UnitX(), 5.0), b(Vec3(0, 3, 0), Vec3(0, 1, 1), 4.0);
  struct Pair : RigidBone {
    const RigidBone &a, &b;
    double k;
    Pair(const RigidBone& a, const RigidBone& b, double k) : a(a), b(b), k(k) {}
    SdfSample evaluate(const Vec3& x) const override {
      const std::array<SdfSample, 2> p{a.evaluate(x), b.evaluate(x)};
      return smooth_min(p, k);
    }
  };
  std::vector<Vec3> pts;
  std::uniform_real_distribution<double> v(-9, 9);
  for (int i = 0; i < 500; ++i) pts.push_back(Vec3(v(rng), v(rng), v(rng)));
  const DerivativeErrors e = derivative_errors(Pair(a, b, k), pts);
  EXPECT_LT(e.grad, 1e-6);
  EXPECT_LT(e.hess, 1e-6);
}

TEST(Bone, HumerusDerivativesMatchFiniteDifferencesEverywhere) {
  const HumerusParams params;
  const HumerusBone humerus(params);
  std::mt19937 rng(21);
  const double rs = params.shaft_radius_mm, ra = params.articular_radius_mm;
  struct Region {
    const char* name;
    std::vector<Vec3> points;
  };
  std::vector<Region> regions;
  // Pieces, away from the joins.
  regions.push_back({"shaft", cylinder_shell(rng, 200, Vec3::Zero(), 2, rs - 3, rs + 3, 0, 2 * M_PI, 40, 270)});
  regions.push_back({"articular", cylinder_shell(rng, 200, Vec3::Zero(), 0, ra - 3, ra + 3, M_PI, 2 * M_PI, -20, 20)});
  regions.push_back({"epicondyle", cylinder_shell(rng, 200, Vec3::Zero(), 0, 3, 9, 0, 2 * M_PI, 29.5, 34)});
  // Blends: shaft–articular fillet all round the shaft, articular rims, shaft top rim,
  // articular end face against the epicondyle bar.
  regions.push_back({"shaft-articular", cylinder_shell(rng, 300, Vec3::Zero(), 2, rs - 2, rs + 3, 0, 2 * M_PI, 4, 16)});
  regions.push_back({"articular rim", cylinder_shell(rng, 200, Vec3::Zero(), 0, ra - 3, ra + 2, M_PI, 2 * M_PI, 25, 30)});
  regions.push_back({"shaft top rim", cylinder_shell(rng, 200, Vec3::Zero(), 2, rs - 3, rs + 2, 0, 2 * M_PI, 287, 292)});
  regions.push_back({"articular-epicondyle", cylinder_shell(rng, 200, Vec3::Zero(), 0, 5, 10, 0, 2 * M_PI, 26, 30)});
  for (const Region& r : regions) {
    const DerivativeErrors e = derivative_errors(humerus, r.points);
    std::printf("humerus %-22s max rel. error: gradient %.2e, Hessian %.2e\n", r.name, e.grad, e.hess);
    EXPECT_LT(e.grad, 1e-6) << r.name;
    EXPECT_LT(e.hess, 1e-6) << r.name;
  }
}

TEST(Bone, HumerusGradientIsUnitNearTheSurface) {
  const HumerusParams params;
  const HumerusBone humerus(params);
  std::mt19937 rng(4);
  const double rs = params.shaft_radius_mm, ra = params.articular_radius_mm;
  const auto grad_range = [&](const std::vector<Vec3>& pts) {
    double lo = 1e9, hi = 0.0;
    for (const Vec3& x : pts) {
      const double n = humerus.evaluate(x).grad.norm();
      lo = std::min(lo, n);
      hi = std::max(hi, n);
    }
    return std::pair(lo, hi);
  };
  // Within 3 mm of the surface outside the blend bands (mid-shaft, the inferior trochlea,
  // the superior articular surface beside the shaft): exact.
  for (const auto& pts : {cylinder_shell(rng, 300, Vec3::Zero(), 2, rs - 3, rs + 3, 0, 2 * M_PI, 30, 280),
                          cylinder_shell(rng, 300, Vec3::Zero(), 0, ra - 3, ra + 3, 1.25 * M_PI, 1.75 * M_PI, -20, 20),
                          cylinder_shell(rng, 300, Vec3::Zero(), 0, ra - 3, ra + 3, 0.15 * M_PI, 0.35 * M_PI, 17, 21)}) {
    const auto [lo, hi] = grad_range(pts);
    EXPECT_GT(lo, 0.98);
    EXPECT_LT(hi, 1.02);
    EXPECT_NEAR(lo, 1.0, 1e-12);  // outside the blend bands the pieces are exact distances
  }
  // In the fillets the log-sum-exp blend is not a distance; measured and bounded.
  const auto [fillet_lo, fillet_hi] = grad_range(cylinder_shell(rng, 2000, Vec3::Zero(), 2, rs, rs + 3, 0, 2 * M_PI, 4, 16));
  std::vector<Vec3> front_back;  // the anterior and posterior fillet, where the muscles run
  for (const Vec3& x : cylinder_shell(rng, 4000, Vec3::Zero(), 2, rs, rs + 3, 0, 2 * M_PI, 4, 16))
    if (std::abs(x[0]) < 4.0) front_back.push_back(x);
  const auto [fb_lo, fb_hi] = grad_range(front_back);
  std::printf("humerus |grad phi| in the shaft-articular fillet: all round [%.3f, %.3f], anterior/posterior "
              "[%.3f, %.3f]\n",
              fillet_lo, fillet_hi, fb_lo, fb_hi);
  EXPECT_GT(fillet_lo, 0.70);
  EXPECT_LT(fillet_hi, 1.0 + 1e-12);
  EXPECT_GT(fb_lo, 0.90);
}

TEST(Bone, HumerusSignsAndDimensions) {
  HumerusParams params;
  const HumerusBone humerus(params);
  EXPECT_LT(humerus.evaluate(Vec3(0, 0, 0)).phi, -10.0);     // hinge axis inside
  EXPECT_NEAR(humerus.evaluate(Vec3(0, 0, 150)).phi, -9.5, 1e-9);  // shaft axis
  EXPECT_NEAR(humerus.evaluate(Vec3(0, 30, 150)).phi, 20.5, 1e-9);
  EXPECT_NEAR(humerus.evaluate(Vec3(0, -10.5, 150)).phi, 1.0, 1e-9);
  EXPECT_NEAR(humerus.evaluate(Vec3(0, 0, -13)).phi, 1.0, 1e-12);  // below the trochlea
  EXPECT_NEAR(humerus.evaluate(Vec3(0, -11, -4)).phi, std::hypot(11, 4) - 12.0, 1e-12);  // posterior-inferior
  EXPECT_GT(humerus.evaluate(Vec3(0, 0, 300)).phi, 0.0);  // above the shaft top
  EXPECT_GT(humerus.evaluate(Vec3(40, 0, 0)).phi, 0.0);
  // Widths along the hinge axis: 2 × 31 mm across the epicondyles, 2 × 28 without them.
  const double with = surface_distance_along(humerus, Vec3::Zero(), Vec3::UnitX(), 60.0);
  params.epicondyles = false;
  const HumerusBone bare(params);
  const double without = surface_distance_along(bare, Vec3::Zero(), Vec3::UnitX(), 60.0);
  std::printf("humerus half-width along the hinge axis: %.3f mm with epicondyles, %.3f mm without\n", with, without);
  EXPECT_NEAR(with, 31.0, 0.1);
  EXPECT_NEAR(without, 28.0, 0.1);
  // Top of the shaft and radius of the trochlea.
  EXPECT_NEAR(surface_distance_along(humerus, Vec3(0, 0, 150), Vec3::UnitZ(), 200.0), 140.0, 0.1);
  EXPECT_NEAR(surface_distance_along(humerus, Vec3::Zero(), Vec3(0, -1, -1).normalized(), 30.0), 12.0, 1e-3);
}

TEST(Bone, HumerusParametersAreValidated) {
  const auto rejects = [](const std::function<void(HumerusParams&)>& change) {
    HumerusParams p;
    change(p);
    EXPECT_THROW(p.validate(), elbow::InputError);
    EXPECT_THROW(HumerusBone{p}, elbow::InputError);
  };
  EXPECT_NO_THROW(HumerusParams{}.validate());
  rejects([](HumerusParams& p) { p.shaft_radius_mm = -1; });
  rejects([](HumerusParams& p) { p.shaft_radius_mm = 13; });                 // wider than the articular cylinder
  rejects([](HumerusParams& p) { p.shaft_bottom_z_mm = 8; });                // rim not buried: a waist
  rejects([](HumerusParams& p) { p.shaft_top_z_mm = 10; });
  rejects([](HumerusParams& p) { p.blend_mm = 0; });
  rejects([](HumerusParams& p) { p.blend_mm = 7; });  // wider than the epicondyle radius
  rejects([](HumerusParams& p) { p.articular_half_length_mm = std::nan(""); });
  rejects([](HumerusParams& p) { p.epicondyle_half_width_mm = 20; });
  rejects([](HumerusParams& p) { p.epicondyle_radius_mm = 12; });
  HumerusParams p;
  p.epicondyles = false;
  p.epicondyle_radius_mm = -1;  // ignored when the epicondyles are off
  EXPECT_NO_THROW(p.validate());
}
