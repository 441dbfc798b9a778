// Material law checks: stress and tangent against finite differences of the law itself,
// closed forms of the uniaxial response, invariance properties and parameter validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/errors.hpp"
#include "fe_core/material.hpp"

using namespace elbow::fe;

namespace {

struct Tissue {
  const char* name;
  double gamma_M;
  int gamma_ST;
};
const Tissue kTissues[] = {
    {"muscle", 1.0, 0}, {"tendon", 0.0, 0}, {"transition", 0.4, 0}, {"fat", 1.0, 1}, {"aponeurosis", 0.99, 0}};

double frob(const Mat3& A) { return A.norm(); }

// Independent force–length relation for the closed-form checks (docs/model.md §3).
double f_ref(const MuscleParams& p, double l) {
  const bool asc = l <= p.lambda_opt;
  const double dW = asc ? p.dW_asc : p.dW_desc, nu = asc ? p.nu_asc : p.nu_desc;
  return std::exp(-std::pow(std::abs((l / p.lambda_opt - 1.0) / dW), nu));
}

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

// A general F (rotation, shear, lateral distortion) with |F a0| = t exactly and det F = J.
// In the basis (a0, b, c): U = [[t, s1, s2], [0, A]], so U a0 = t a0 and det U = t det A.
Mat3 random_F(std::mt19937& rng, const Vec3& a0, double t, double J) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Vec3 b = a0.unitOrthogonal();
  Vec3 c = a0.cross(b);
  Mat3 Q;
  Q << a0, b, c;
  Eigen::Matrix2d A;
  A << 1.0 + u(rng), u(rng), u(rng), 1.0 + u(rng);
  A *= std::sqrt(J / (t * A.determinant()));
  Mat3 U = Mat3::Zero();
  U(0, 0) = t;
  U(0, 1) = u(rng);
  U(0, 2) = u(rng);
  U.block<2, 2>(1, 1) = A;
  return random_rotation(rng) * Q * U * Q.transpose();
}

// Parameter sets that switch all but one contribution off (same tissue mixing).
MuscleParams only_iso(MuscleParams p) {
  p.c3_M_MPa = p.c3_T_MPa = 0.0;
  p.S_max_MPa = 0.0;
  return p;
}
MuscleParams only_passive(MuscleParams p) {
  p.c1_M_MPa = p.c2_M_MPa = p.c1_T_MPa = p.c2_T_MPa = 0.0;
  p.S_max_MPa = 0.0;
  return p;
}
MuscleParams only_active(MuscleParams p) {
  p.c1_M_MPa = p.c2_M_MPa = p.c1_T_MPa = p.c2_T_MPa = 0.0;
  p.c3_M_MPa = p.c3_T_MPa = 0.0;
  return p;
}

// S = 2 ∂Ψ/∂C by central differences; an off-diagonal perturbation moves C_ij and C_ji
// together, so dΨ/dh = 2 ∂Ψ/∂C_ij = S_ij, while a diagonal one gives dΨ/dh = S_ii / 2.
Mat3 fd_stress(const MuscleLaw& law, const TissuePoint& pt, const Mat3& C, double h) {
  Mat3 S;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      Mat3 dC = Mat3::Zero();
      dC(i, j) = dC(j, i) = h;
      const double d = (law.evaluate(pt, C + dC).psi_MPa - law.evaluate(pt, C - dC).psi_MPa) / (2.0 * h);
      S(i, j) = S(j, i) = (i == j) ? 2.0 * d : d;
    }
  return S;
}

constexpr int kVi[6] = {0, 1, 2, 0, 1, 0};
constexpr int kVj[6] = {0, 1, 2, 1, 2, 2};

Vec6 voigt_stress(const Mat3& S) {
  Vec6 v;
  for (int I = 0; I < 6; ++I) v(I) = S(kVi[I], kVj[I]);
  return v;
}

// D = ∂S_v/∂E_v with E_v = [E11, E22, E33, 2E12, 2E23, 2E13]: a step h in E11 is 2h in C11,
// a step h in the engineering shear 2E12 is h in C12 and C21.
Mat6 fd_tangent(const MuscleLaw& law, const TissuePoint& pt, const Mat3& C, double h) {
  Mat6 D;
  for (int J = 0; J < 6; ++J) {
    const int k = kVi[J], l = kVj[J];
    Mat3 dC = Mat3::Zero();
    if (k == l) {
      dC(k, k) = 2.0 * h;
    } else {
      dC(k, l) = dC(l, k) = h;
    }
    D.col(J) = (voigt_stress(law.evaluate(pt, C + dC).S) - voigt_stress(law.evaluate(pt, C - dC).S)) / (2.0 * h);
  }
  return D;
}

struct Case {
  std::string label;
  MuscleParams params;
  double alpha;
  TissuePoint point;
  Mat3 C;
  double lambda;  // intended fibre stretch
};

// Every tissue × α × fibre-stretch regime × (J = 1, J ≠ 1) × (no pre-stretch, pre-stretch) × muscle.
std::vector<Case> make_cases() {
  std::mt19937 rng(20170401);
  std::vector<Case> cases;
  for (const bool biceps : {false, true}) {
    for (const double pre : {1.0, 1.2, 0.85}) {
      MuscleParams p = biceps ? MuscleParams::biceps() : MuscleParams::triceps();
      p.fibre_slack_M = pre;
      if (pre < 1.0) p.connective_share_M = 0.3;  // slack fibres with connective tissue (docs/model.md §4)
      const double lo = p.lambda_opt;
      // λ < 1; between 1 and λ_opt; just below, at and just above λ_opt; far on the descending limb.
      const double lambdas[] = {0.8, 1.12, 0.97 * lo, lo, 1.04 * lo, 1.6};
      for (const Tissue& t : kTissues) {
        for (const double alpha : {0.0, 0.5, 1.0}) {
          for (const double lambda : lambdas) {
            for (const bool unit_J : {true, false}) {
              Case c;
              c.params = p;
              c.alpha = alpha;
              c.point.gamma_M = t.gamma_M;
              c.point.gamma_ST = t.gamma_ST;
              c.point.a0 = random_unit(rng);
              const double lp = 1.0 + t.gamma_M * (pre - 1.0);
              const double J = unit_J ? 1.0 : (lambda < 1.2 ? 1.15 : 0.9);
              const Mat3 F = random_F(rng, c.point.a0, lambda / lp, J);
              c.C = F.transpose() * F;
              c.lambda = lambda;
              c.label = std::string(biceps ? "biceps" : "triceps") + " " + t.name + " alpha=" +
                        std::to_string(alpha) + " lambda=" + std::to_string(lambda) + " J=" + std::to_string(J) +
                        " pre=" + std::to_string(pre);
              cases.push_back(c);
            }
          }
        }
      }
    }
  }
  return cases;
}

}  // namespace

TEST(MaterialLaw, CasesHitTheIntendedFibreStretch) {
  for (const Case& c : make_cases()) {
    const MuscleLaw law(c.params, c.alpha);
    const MaterialResponse r = law.evaluate(c.point, c.C);
    EXPECT_NEAR(r.fibre_stretch, c.lambda, 1e-14) << c.label;
    EXPECT_NEAR(law.fibre_stretch(c.point, c.C), r.fibre_stretch, 1e-15) << c.label;
  }
}

TEST(MaterialLaw, StressIsTwiceEnergyGradientByFiniteDifferences) {
  double worst_total = 0.0, worst_part = 0.0;
  int n = 0;
  for (const Case& c : make_cases()) {
    SCOPED_TRACE(c.label);
    const MuscleLaw law(c.params, c.alpha);
    const MaterialResponse r = law.evaluate(c.point, c.C);
    const Mat3 S_fd = fd_stress(law, c.point, c.C, 1e-6);
    const double err = frob(S_fd - r.S) / frob(r.S);
    EXPECT_LE(err, 1e-6);
    worst_total = std::max(worst_total, err);
    // Each contribution against the energy of a law that has only that contribution, so a
    // small part (active next to tendon passive) cannot hide behind a large one.
    const MuscleLaw iso(only_iso(c.params), c.alpha), pas(only_passive(c.params), c.alpha),
        act(only_active(c.params), c.alpha);
    const struct {
      const MuscleLaw* law;
      const Mat3* S;
      const char* name;
    } parts[] = {{&iso, &r.S_iso, "iso"}, {&pas, &r.S_passive, "passive"}, {&act, &r.S_active, "active"}};
    for (const auto& part : parts) {
      const Mat3 Sp_fd = fd_stress(*part.law, c.point, c.C, 1e-6);
      const double scale = std::max(frob(*part.S), 1e-4 * frob(r.S));
      const double e = frob(Sp_fd - *part.S) / scale;
      EXPECT_LE(e, 1e-6) << part.name;
      worst_part = std::max(worst_part, e);
    }
    ++n;
  }
  EXPECT_GT(n, 700);
  std::printf("[ info ] %d cases, worst relative FD error of S: total %.2e, per part %.2e\n", n, worst_total,
              worst_part);
}

TEST(MaterialLaw, TangentIsStrainDerivativeOfStressByFiniteDifferences) {
  double worst = 0.0;
  for (const Case& c : make_cases()) {
    SCOPED_TRACE(c.label);
    const MuscleParams variants[] = {c.params, only_iso(c.params), only_passive(c.params), only_active(c.params)};
    for (const MuscleParams& p : variants) {
      const MuscleLaw law(p, c.alpha);
      const MaterialResponse r = law.evaluate(c.point, c.C);
      const double nD = r.D.norm();
      if (nD == 0.0) {  // contribution switched off for this tissue (e.g. active in tendon)
        EXPECT_EQ(fd_tangent(law, c.point, c.C, 1e-6).norm(), 0.0);
        continue;
      }
      const double err = (fd_tangent(law, c.point, c.C, 1e-6) - r.D).norm() / nD;
      EXPECT_LE(err, 1e-6);
      worst = std::max(worst, err);
    }
  }
  std::printf("[ info ] worst relative FD error of D: %.2e\n", worst);
}

TEST(MaterialLaw, TangentIsSymmetric) {
  for (const Case& c : make_cases()) {
    const MaterialResponse r = MuscleLaw(c.params, c.alpha).evaluate(c.point, c.C);
    EXPECT_LE((r.D - r.D.transpose()).norm(), 1e-13 * r.D.norm()) << c.label;
  }
}

// Skipping the energy or the tangent leaves every other output bit-identical and marks the
// skipped one NaN, so the element's cheaper evaluation is the same law.
TEST(MaterialLaw, PartialEvaluationMatchesFullEvaluation) {
  for (const Case& c : make_cases()) {
    const MuscleLaw law(c.params, c.alpha);
    const MaterialResponse full = law.evaluate(c.point, c.C);
    for (const EvaluationRequest request : {EvaluationRequest{false, true}, EvaluationRequest{true, false},
                                            EvaluationRequest{false, false}}) {
      const MaterialResponse part = law.evaluate(c.point, c.C, request);
      EXPECT_EQ((part.S - full.S).cwiseAbs().maxCoeff(), 0.0) << c.label;
      EXPECT_EQ((part.S_iso - full.S_iso).cwiseAbs().maxCoeff(), 0.0) << c.label;
      EXPECT_EQ((part.S_passive - full.S_passive).cwiseAbs().maxCoeff(), 0.0) << c.label;
      EXPECT_EQ((part.S_active - full.S_active).cwiseAbs().maxCoeff(), 0.0) << c.label;
      EXPECT_EQ(part.fibre_stretch, full.fibre_stretch) << c.label;
      if (request.energy) EXPECT_EQ(part.psi_MPa, full.psi_MPa) << c.label;
      else EXPECT_TRUE(std::isnan(part.psi_MPa)) << c.label;
      if (request.tangent) EXPECT_EQ((part.D - full.D).cwiseAbs().maxCoeff(), 0.0) << c.label;
      else EXPECT_TRUE(part.D.array().isNaN().all()) << c.label;
    }
  }
}

TEST(MaterialLaw, IsotropicPartIsStressFreeAtReference) {
  for (const Tissue& t : kTissues) {
    TissuePoint pt;
    pt.gamma_M = t.gamma_M;
    pt.gamma_ST = t.gamma_ST;
    const MaterialResponse r = MuscleLaw(MuscleParams::triceps(), 1.0).evaluate(pt, Mat3::Identity());
    EXPECT_LE(r.S_iso.cwiseAbs().maxCoeff(), 1e-15) << t.name;
    EXPECT_LE(std::abs(r.psi_MPa), 1e-15) << t.name;  // Ψ_act(1) = 0 by the choice of constant
    EXPECT_EQ(r.S_passive.norm(), 0.0) << t.name;     // λ = 1: Markert stress 0
  }
}

TEST(MaterialLaw, IsochoricPartIgnoresPureDilatation) {
  // C = k² I has Ī1 = Ī2 = 3 for every k, so Ψ_iso and S_iso must vanish when J ≠ 1 too.
  for (const double k : {0.8, 0.95, 1.07, 1.3}) {
    TissuePoint fat;  // isotropic only
    fat.gamma_ST = 1;
    const MaterialResponse r = MuscleLaw(MuscleParams::triceps(), 0.0).evaluate(fat, k * k * Mat3::Identity());
    EXPECT_LE(r.S_iso.cwiseAbs().maxCoeff(), 1e-15) << k;
    EXPECT_LE(std::abs(r.psi_MPa), 1e-15) << k;
  }
}

TEST(MaterialLaw, ExtremeStretchesStayFinite) {
  for (const double lambda : {1e-3, 0.05, 0.3, 2.5, 4.0}) {
    for (const Tissue& t : kTissues) {
      TissuePoint pt;
      pt.gamma_M = t.gamma_M;
      pt.gamma_ST = t.gamma_ST;
      Mat3 C = Mat3::Identity();
      C(0, 0) = lambda * lambda;
      C(1, 1) = C(2, 2) = 1.0 / lambda;
      const MaterialResponse r = MuscleLaw(MuscleParams::biceps(), 1.0).evaluate(pt, C);
      EXPECT_TRUE(std::isfinite(r.psi_MPa) && r.S.allFinite() && r.D.allFinite()) << t.name << " " << lambda;
    }
  }
}

TEST(MaterialLaw, ObjectiveUnderRotationOfF) {
  std::mt19937 rng(7);
  for (const Case& c : make_cases()) {
    const MuscleLaw law(c.params, c.alpha);
    // Recover some F with FᵀF = C, rotate it, and rebuild C.
    const Eigen::SelfAdjointEigenSolver<Mat3> es(c.C);
    const Mat3 U = es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
    const Mat3 F = random_rotation(rng) * U;
    const Mat3 C2 = F.transpose() * F;
    const Mat3 F3 = random_rotation(rng) * F;  // a second rotation of the same stretch
    const Mat3 C3 = F3.transpose() * F3;
    const MaterialResponse r1 = law.evaluate(c.point, c.C), r2 = law.evaluate(c.point, C2),
                           r3 = law.evaluate(c.point, C3);
    EXPECT_LE(frob(r2.S - r1.S), 1e-10 * frob(r1.S)) << c.label;
    EXPECT_LE(frob(r3.S - r2.S), 1e-10 * frob(r1.S)) << c.label;
    EXPECT_NEAR(r2.psi_MPa, r1.psi_MPa, 1e-10 * std::max(1.0, std::abs(r1.psi_MPa))) << c.label;
  }
}

TEST(MaterialLaw, ForceLengthPeakHasNoNaN) {
  for (const MuscleParams& p : {MuscleParams::biceps(), MuscleParams::triceps()}) {
    const MuscleLaw law(p, 1.0);
    TissuePoint pt;  // a0 = e1
    Mat3 C = Mat3::Identity();
    C(0, 0) = p.lambda_opt * p.lambda_opt;
    const MaterialResponse r = law.evaluate(pt, C);
    ASSERT_EQ(r.fibre_stretch, p.lambda_opt);  // exactly x = 0 in f
    EXPECT_TRUE(r.S.allFinite());
    EXPECT_TRUE(r.D.allFinite());
    EXPECT_TRUE(std::isfinite(r.psi_MPa));
    EXPECT_NEAR(r.S_active(0, 0), p.S_max_MPa / (p.lambda_opt * p.lambda_opt), 1e-15);
  }
}

TEST(MaterialLaw, ActiveEnergyIsIntegralOfForceLength) {
  // Independent check of Ψ_act = S_max ∫_1^λ f(s)/s ds by composite Simpson, split at λ_opt.
  for (const MuscleParams& p0 : {MuscleParams::biceps(), MuscleParams::triceps()}) {
    const MuscleLaw law(only_active(p0), 1.0);
    auto simpson = [&](double a, double b) {
      const int n = 20000;
      const double h = (b - a) / n;
      double s = f_ref(p0, a) / a + f_ref(p0, b) / b;
      for (int i = 1; i < n; ++i) {
        const double x = a + i * h;
        s += (i % 2 ? 4.0 : 2.0) * f_ref(p0, x) / x;
      }
      return s * h / 3.0;
    };
    for (const double lambda : {0.6, 0.9, 1.0, 1.2, p0.lambda_opt, 1.5, 1.9}) {
      double want = 0.0;
      if (lambda <= p0.lambda_opt) {
        want = simpson(1.0, lambda);
      } else {
        want = simpson(1.0, p0.lambda_opt) + simpson(p0.lambda_opt, lambda);
      }
      want *= p0.S_max_MPa;
      TissuePoint pt;
      Mat3 C = Mat3::Identity();
      C(0, 0) = lambda * lambda;
      EXPECT_NEAR(law.evaluate(pt, C).psi_MPa, want, 1e-13) << lambda;
    }
  }
}

TEST(MaterialLaw, UniaxialMatchesClosedForms) {
  for (const MuscleParams& p : {MuscleParams::biceps(), MuscleParams::triceps()}) {
    const MuscleLaw law(p, 1.0);
    TissuePoint pt;  // muscle tissue, γM = 1, γST = 0
    for (const double L : {0.6, 0.95, 1.0, 1.1, 1.25, p.lambda_opt, 1.45, 1.6, 1.8}) {
      const UniaxialStress u = uniaxial_fibre_stress(law, pt, L);
      // σ11 - σ22 with F = diag(L, L^-1/2, L^-1/2): the C⁻¹ terms give a multiple of I and cancel.
      const double iso = 2.0 * (L * L - 1.0 / L) * (p.c1_M_MPa + p.c2_M_MPa / L);
      // Fibre (λ = L, S_22 = 0): σ11 = L² S11 = L² (1/λ) dΨ/dλ = λ dΨ/dλ, i.e. c3(λ^c4 - 1) and S_max f(λ).
      const double pas = L >= 1.0 ? p.c3_M_MPa * (std::pow(L, p.c4_M) - 1.0) : 0.0;
      const double act = p.S_max_MPa * f_ref(p, L);
      auto rel = [](double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); };
      if (L == 1.0) {
        EXPECT_LE(std::abs(u.sigma_iso_MPa), 1e-16);
      } else {
        EXPECT_LE(rel(u.sigma_iso_MPa, iso), 1e-12) << L;
      }
      if (pas == 0.0) {
        EXPECT_EQ(u.sigma_passive_MPa, 0.0) << L;
      } else {
        EXPECT_LE(rel(u.sigma_passive_MPa, pas), 1e-12) << L;
      }
      EXPECT_LE(rel(u.sigma_active_MPa, act), 1e-12) << L;
      EXPECT_LE(rel(u.sigma_total_MPa, u.sigma_iso_MPa + u.sigma_passive_MPa + u.sigma_active_MPa), 1e-15);
      EXPECT_EQ(u.stretch, L);
    }
  }
  // Spot values of the triceps (Table 1) at the peak of the force–length curve.
  const UniaxialStress t = uniaxial_fibre_stress(MuscleLaw(MuscleParams::triceps(), 1.0), TissuePoint{}, 1.3);
  EXPECT_NEAR(t.sigma_active_MPa, 0.3, 1e-15);
  EXPECT_NEAR(t.sigma_iso_MPa, 7.102672189349114e-02, 1e-15);
  EXPECT_NEAR(t.sigma_passive_MPa, 9.795515454973e-03, 1e-14);
}

// docs/model.md §4: the connective tissue is isotropic tissue in parallel with the fibres, so a share s
// scales both fibre terms of muscle tissue by 1 − s γM and leaves the matrix and tendon alone.
TEST(MaterialLaw, ConnectiveShareScalesTheFibreTermsOnly) {
  MuscleParams p = MuscleParams::biceps();
  p.fibre_slack_M = 0.9;
  MuscleParams q = p;
  q.connective_share_M = 0.35;
  const double L = 1.4;  // λ = 0.9 · 1.4 = 1.26: passive and active fibre terms both non-zero
  for (const double gamma_M : {1.0, 0.6, 0.0}) {
    TissuePoint pt;
    pt.gamma_M = gamma_M;
    const UniaxialStress a = uniaxial_fibre_stress(MuscleLaw(p, 0.7), pt, L);
    const UniaxialStress b = uniaxial_fibre_stress(MuscleLaw(q, 0.7), pt, L);
    const double w = 1.0 - 0.35 * gamma_M;
    EXPECT_DOUBLE_EQ(b.sigma_iso_MPa, a.sigma_iso_MPa) << gamma_M;
    EXPECT_NEAR(b.sigma_passive_MPa, w * a.sigma_passive_MPa, 1e-15 + 1e-13 * std::abs(a.sigma_passive_MPa)) << gamma_M;
    EXPECT_NEAR(b.sigma_active_MPa, w * a.sigma_active_MPa, 1e-15 + 1e-13 * std::abs(a.sigma_active_MPa)) << gamma_M;
    if (gamma_M > 0.0) {
      EXPECT_GT(a.sigma_active_MPa, 0.0);
    }
  }
  EXPECT_GT(uniaxial_fibre_stress(MuscleLaw(p, 0.0), TissuePoint{}, L).sigma_passive_MPa, 0.0);
}

// λ_s < 1: the fibres of the stress-free mesh are slack, so a muscle point carries no fibre
// stress until its stretch reaches 1/λ_s, and then exactly the law at λ = λ_s L (docs/model.md §3–4).
TEST(MaterialLaw, SlackFibresCarryNothingUntilTaut) {
  MuscleParams p = MuscleParams::triceps();
  p.fibre_slack_M = 0.9;
  const MuscleLaw law(p, 0.0);
  EXPECT_EQ(uniaxial_fibre_stress(law, TissuePoint{}, 1.1).sigma_passive_MPa, 0.0);  // λ = 0.99
  const double L = 1.25, lam = 0.9 * L;
  const UniaxialStress u = uniaxial_fibre_stress(law, TissuePoint{}, L);
  EXPECT_NEAR(u.sigma_passive_MPa / (p.c3_M_MPa * (std::pow(lam, p.c4_M) - 1.0)), 1.0, 1e-12);
}

TEST(MaterialLaw, UniaxialMixtureWeightsAndPreStretch) {
  MuscleParams p = MuscleParams::triceps();
  p.fibre_slack_M = 1.1;
  const double L = 1.2;
  // Tendon: no active stress (α γM = 0), tendon stiffness, no pre-stretch (λ_pre(0) = 1).
  TissuePoint tendon;
  tendon.gamma_M = 0.0;
  const UniaxialStress ut = uniaxial_fibre_stress(MuscleLaw(p, 1.0), tendon, L);
  EXPECT_EQ(ut.sigma_active_MPa, 0.0);
  EXPECT_NEAR(ut.sigma_passive_MPa / (p.c3_T_MPa * (std::pow(L, p.c4_T) - 1.0)), 1.0, 1e-12);
  EXPECT_NEAR(ut.sigma_iso_MPa / (2.0 * (L * L - 1.0 / L) * (p.c1_T_MPa + p.c2_T_MPa / L)), 1.0, 1e-12);
  // Fat: isotropic only.
  TissuePoint fat;
  fat.gamma_ST = 1;
  const UniaxialStress uf = uniaxial_fibre_stress(MuscleLaw(p, 1.0), fat, L);
  EXPECT_EQ(uf.sigma_passive_MPa, 0.0);
  EXPECT_EQ(uf.sigma_active_MPa, 0.0);
  // Muscle with pre-stretch: the fibre sees λ = λ_pre L, σ = λ dΨ/dλ.
  const UniaxialStress um = uniaxial_fibre_stress(MuscleLaw(p, 0.5), TissuePoint{}, L);
  const double lam = 1.1 * L;
  EXPECT_NEAR(um.sigma_passive_MPa / (p.c3_M_MPa * (std::pow(lam, p.c4_M) - 1.0)), 1.0, 1e-12);
  EXPECT_NEAR(um.sigma_active_MPa / (0.5 * p.S_max_MPa * f_ref(p, lam)), 1.0, 1e-12);
  // Transition zone γM = 0.4: interpolated c3, c4 and λ_pre, active weighted by α γM.
  TissuePoint tr;
  tr.gamma_M = 0.4;
  const UniaxialStress ux = uniaxial_fibre_stress(MuscleLaw(p, 1.0), tr, L);
  const double lam_x = (1.0 + 0.4 * 0.1) * L;
  const double c3 = 0.4 * p.c3_M_MPa + 0.6 * p.c3_T_MPa, c4 = 0.4 * p.c4_M + 0.6 * p.c4_T;
  EXPECT_NEAR(ux.sigma_passive_MPa / (c3 * (std::pow(lam_x, c4) - 1.0)), 1.0, 1e-12);
  EXPECT_NEAR(ux.sigma_active_MPa / (0.4 * p.S_max_MPa * f_ref(p, lam_x)), 1.0, 1e-12);
}

TEST(MaterialLaw, InadmissibleDeformationGivesNaN) {
  const MuscleLaw law(MuscleParams::biceps(), 0.5);
  Mat3 C = Mat3::Identity();
  C(2, 2) = -1.0;
  const MaterialResponse r = law.evaluate(TissuePoint{}, C);
  EXPECT_TRUE(std::isnan(r.psi_MPa));
  EXPECT_TRUE(std::isnan(r.S(0, 0)));
  EXPECT_TRUE(std::isnan(r.D(0, 0)));
}

TEST(MaterialLaw, BadTissuePointThrows) {
  const MuscleLaw law(MuscleParams::biceps(), 0.5);
  TissuePoint a;
  a.gamma_M = 1.5;
  EXPECT_THROW(law.evaluate(a, Mat3::Identity()), elbow::InputError);
  TissuePoint b;
  b.gamma_ST = 2;
  EXPECT_THROW(law.evaluate(b, Mat3::Identity()), elbow::InputError);
  TissuePoint c;
  c.a0 = Vec3(1.0, 1.0, 0.0);
  EXPECT_THROW(law.evaluate(c, Mat3::Identity()), elbow::InputError);
  EXPECT_THROW(uniaxial_fibre_stress(law, TissuePoint{}, 0.0), elbow::InputError);
  EXPECT_THROW(uniaxial_fibre_stress(law, TissuePoint{}, std::nan("")), elbow::InputError);
}

TEST(MuscleParams, TableOneValues) {
  const MuscleParams t = MuscleParams::triceps(), b = MuscleParams::biceps();
  EXPECT_EQ(t.c3_M_MPa, 4.02e-7);
  EXPECT_EQ(t.c4_M, 38.5);
  EXPECT_EQ(b.c3_M_MPa, 3.57e-8);
  EXPECT_EQ(b.c4_M, 42.6);
  EXPECT_EQ(t.dW_asc, 0.30);
  EXPECT_EQ(t.dW_desc, 0.10);
  EXPECT_EQ(b.dW_asc, 0.25);
  EXPECT_EQ(b.dW_desc, 0.15);
  EXPECT_EQ(b.nu_asc, 3.0);
  EXPECT_EQ(t.lambda_opt, 1.30);
  EXPECT_EQ(b.lambda_opt, 1.35);
  for (const MuscleParams& p : {t, b}) {
    EXPECT_EQ(p.c1_M_MPa, 3.56e-2);
    EXPECT_EQ(p.c2_M_MPa, 3.86e-3);
    EXPECT_EQ(p.c1_T_MPa, 2.31);
    EXPECT_EQ(p.c2_T_MPa, 1.15e-6);
    EXPECT_EQ(p.c3_T_MPa, 7.99);
    EXPECT_EQ(p.c4_T, 16.6);
    EXPECT_EQ(p.nu_desc, 4.0);
    EXPECT_EQ(p.S_max_MPa, 0.30);
    EXPECT_EQ(p.fibre_slack_M, 1.0);
    EXPECT_NO_THROW(p.validate());
  }
}

TEST(MuscleParams, ValidationRejectsEachBadClass) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Bad {
    const char* name;
    double MuscleParams::*field;
    std::vector<double> values;
  };
  const std::vector<Bad> bad = {
      {"c1_M_MPa", &MuscleParams::c1_M_MPa, {-1e-3, nan}}, {"c2_M_MPa", &MuscleParams::c2_M_MPa, {-1e-3, nan}},
      {"c3_M_MPa", &MuscleParams::c3_M_MPa, {-1e-3, nan}}, {"c4_M", &MuscleParams::c4_M, {0.0, -2.0, nan}},
      {"c1_T_MPa", &MuscleParams::c1_T_MPa, {-1e-3, nan}}, {"c2_T_MPa", &MuscleParams::c2_T_MPa, {-1e-3, nan}},
      {"c3_T_MPa", &MuscleParams::c3_T_MPa, {-1e-3, nan}}, {"c4_T", &MuscleParams::c4_T, {0.0, -2.0, nan}},
      {"dW_asc", &MuscleParams::dW_asc, {0.0, -0.1, nan}}, {"dW_desc", &MuscleParams::dW_desc, {0.0, -0.1, nan}},
      {"nu_asc", &MuscleParams::nu_asc, {0.0, -1.0, nan}}, {"nu_desc", &MuscleParams::nu_desc, {0.0, -1.0, nan}},
      {"lambda_opt", &MuscleParams::lambda_opt, {0.0, -1.3, nan}},
      {"S_max_MPa", &MuscleParams::S_max_MPa, {-0.3, nan}},
      {"fibre_slack_M", &MuscleParams::fibre_slack_M, {0.0, -1.0, nan}},
      {"connective_share_M", &MuscleParams::connective_share_M, {-0.1, 1.0, 1.5, nan}},
  };
  for (const Bad& b : bad) {
    for (const double v : b.values) {
      MuscleParams p = MuscleParams::triceps();
      p.*b.field = v;
      try {
        p.validate();
        ADD_FAILURE() << b.name << " = " << v << " accepted";
      } catch (const elbow::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(b.name), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      }
      EXPECT_THROW(MuscleLaw(p, 0.5), elbow::InputError) << b.name;
    }
  }
  // Zero stiffness and zero S_max are allowed (a contribution switched off).
  MuscleParams z = MuscleParams::biceps();
  z.c1_M_MPa = z.c3_T_MPa = z.S_max_MPa = 0.0;
  EXPECT_NO_THROW(z.validate());
}

TEST(MuscleLawCtor, RejectsBadActivation) {
  for (const double a : {-0.01, 1.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(MuscleLaw(MuscleParams::biceps(), a), elbow::InputError) << a;
  }
  EXPECT_NO_THROW(MuscleLaw(MuscleParams::biceps(), 0.0));
  EXPECT_NO_THROW(MuscleLaw(MuscleParams::biceps(), 1.0));
}
