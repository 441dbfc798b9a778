// Muscle–tendon mixture law: see material.hpp for the interface and docs/material.md for
// the derivation summary. Tensor identities follow Holzapfel, Nonlinear Solid Mechanics
// (2000), ch. 2 (derivatives of the invariants) and ch. 6 (stress and elasticity tensors
// of an energy written in I1, I2, I3).
#include "fe_core/material.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "common/errors.hpp"

namespace elbow::fe {

// ---------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------

MuscleParams MuscleParams::triceps() {
  MuscleParams p{};
  // Table 1 of the paper, triceps column (docs/model.md §3 table).
  p.c1_M_MPa = 3.56e-2;
  p.c2_M_MPa = 3.86e-3;
  p.c3_M_MPa = 4.02e-7;
  p.c4_M = 38.5;
  p.c1_T_MPa = 2.31;
  p.c2_T_MPa = 1.15e-6;
  p.c3_T_MPa = 7.99;
  p.c4_T = 16.6;
  p.dW_asc = 0.30;
  p.dW_desc = 0.10;
  p.nu_asc = 4.0;
  p.nu_desc = 4.0;
  p.lambda_opt = 1.30;
  p.S_max_MPa = 0.30;
  p.fibre_slack_M = 1.0;
  return p;
}

MuscleParams MuscleParams::biceps() {
  MuscleParams p{};
  // Table 1 of the paper, biceps column (docs/model.md §3 table).
  p.c1_M_MPa = 3.56e-2;
  p.c2_M_MPa = 3.86e-3;
  p.c3_M_MPa = 3.57e-8;
  p.c4_M = 42.6;
  p.c1_T_MPa = 2.31;
  p.c2_T_MPa = 1.15e-6;
  p.c3_T_MPa = 7.99;
  p.c4_T = 16.6;
  p.dW_asc = 0.25;
  p.dW_desc = 0.15;
  p.nu_asc = 3.0;
  p.nu_desc = 4.0;
  p.lambda_opt = 1.35;
  p.S_max_MPa = 0.30;
  p.fibre_slack_M = 1.0;
  return p;
}

namespace {

[[noreturn]] void bad_param(const char* name, const char* requirement, double value) {
  std::ostringstream os;
  os.precision(17);
  os << "material parameter " << name << " must be " << requirement << " (got " << value << ")";
  throw elbow::InputError(os.str());
}

// Stiffnesses may be zero (a contribution switched off) but never negative or NaN.
void require_nonneg(const char* name, double v) {
  if (!std::isfinite(v) || v < 0.0) bad_param(name, "finite and >= 0", v);
}
void require_pos(const char* name, double v) {
  if (!std::isfinite(v) || v <= 0.0) bad_param(name, "finite and > 0", v);
}

}  // namespace

void MuscleParams::validate() const {
  require_nonneg("c1_M_MPa", c1_M_MPa);
  require_nonneg("c2_M_MPa", c2_M_MPa);
  require_nonneg("c3_M_MPa", c3_M_MPa);
  require_pos("c4_M", c4_M);  // c4 divides Ψ_pas (docs/model.md §3)
  require_nonneg("c1_T_MPa", c1_T_MPa);
  require_nonneg("c2_T_MPa", c2_T_MPa);
  require_nonneg("c3_T_MPa", c3_T_MPa);
  require_pos("c4_T", c4_T);
  require_pos("dW_asc", dW_asc);  // ΔW divides the force–length argument
  require_pos("dW_desc", dW_desc);
  require_pos("nu_asc", nu_asc);
  require_pos("nu_desc", nu_desc);
  require_pos("lambda_opt", lambda_opt);
  require_nonneg("S_max_MPa", S_max_MPa);
  require_pos("fibre_slack_M", fibre_slack_M);  // λ = λ_s sqrt(I4) must stay > 0 (docs/model.md §4)
  if (!(connective_share_M >= 0.0 && connective_share_M < 1.0))
    throw elbow::InputError("connective_share_M must be in [0, 1), got " + std::to_string(connective_share_M));
}

// ---------------------------------------------------------------------------------------
// Scalar fibre functions of λ
// ---------------------------------------------------------------------------------------
namespace {

// 8-point Gauss–Legendre rule on [-1, 1] (standard tabulated values).
constexpr double kGLx[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                            -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                            0.7966664774136267,  0.9602898564975363};
constexpr double kGLw[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                            0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                            0.2223810344533745, 0.1012285362903763};

struct Branch {
  double dW, nu;
};

Branch branch(const MuscleParams& p, double lambda) {
  // Ascending limb up to and including λ_opt, descending above (paper eq. 12, docs/model.md §3).
  return lambda <= p.lambda_opt ? Branch{p.dW_asc, p.nu_asc} : Branch{p.dW_desc, p.nu_desc};
}

// Force–length relation f(λ) = exp(-|(λ/λ_opt - 1)/ΔW|^ν) (docs/model.md §3) and df/dλ.
struct FL {
  double f, df;
};
FL force_length(const MuscleParams& p, double lambda) {
  const Branch b = branch(p, lambda);
  const double x = lambda / p.lambda_opt - 1.0;
  if (x == 0.0) return {1.0, 0.0};  // |x|^ν and |x|^(ν-1) would be 0^p: take the limit explicitly
  const double y = std::abs(x) / b.dW;
  // Table 1 has ν = 3 and 4: multiply instead of pow (this sits inside the energy quadrature).
  const double ynm1 = b.nu == 4.0 ? y * y * y : b.nu == 3.0 ? y * y : std::pow(y, b.nu - 1.0);
  const double f = std::exp(-ynm1 * y);
  const double dydl = (x > 0.0 ? 1.0 : -1.0) / (b.dW * p.lambda_opt);
  return {f, -f * b.nu * ynm1 * dydl};
}

// G(λ) = ∫_{λ_opt}^{λ} f(s)/s ds, integrated in τ = ln(s/λ_opt) so the 1/s weight disappears
// (dτ = ds/s) and the integrand stays bounded by 1 even as λ → 0. Starting at λ_opt keeps
// each integral on one branch of f, where f is smooth, so plain Gauss–Legendre panels
// converge fast: panel width 0.35 ΔW with 8 points gives ~1e-15 absolute on Table 1 data.
double log_integral_fl(const MuscleParams& p, double lambda) {
  const Branch b = branch(p, lambda);
  double tau_end = std::log(lambda / p.lambda_opt);
  // Beyond |x| = ΔW·745^(1/ν) f underflows to 0 in double, so stop integrating there.
  const double x_cut = b.dW * std::pow(745.0, 1.0 / b.nu);
  if (tau_end > 0.0) {
    tau_end = std::min(tau_end, std::log1p(x_cut));
  } else if (x_cut < 1.0) {
    tau_end = std::max(tau_end, std::log1p(-x_cut));
  }
  const double h = 0.35 * b.dW;
  // Capping the panel count (in double, before the cast) bounds the cost and keeps the cast
  // defined for absurd inputs (|ln(λ/λ_opt)| > ~1400 ΔW); accuracy then degrades gracefully.
  const int n = static_cast<int>(std::clamp(std::ceil(std::abs(tau_end) / h), 1.0, 4096.0));
  const double d = tau_end / n;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const double mid = (k + 0.5) * d;
    double panel = 0.0;
    for (int i = 0; i < 8; ++i) {
      const double s = p.lambda_opt * std::exp(mid + 0.5 * d * kGLx[i]);
      panel += kGLw[i] * force_length(p, s).f;
    }
    sum += 0.5 * d * panel;
  }
  return sum;
}

// Value, first and second derivative of a fibre energy g(λ).
struct Fibre3 {
  double g, dg, d2g;
};

// Markert passive fibre (paper eq. 7, docs/model.md §3); zero in compression.
Fibre3 passive_fibre(double c3, double c4, double lambda, bool want_energy) {
  if (lambda < 1.0) return {0.0, 0.0, 0.0};
  const double lc4 = std::pow(lambda, c4);
  const double g = want_energy ? (c3 / c4) * (lc4 - 1.0) - c3 * std::log(lambda) : 0.0;
  const double dg = c3 * (lc4 - 1.0) / lambda;                           // docs/model.md §3
  const double d2g = c3 * c4 * lc4 / (lambda * lambda) - dg / lambda;   // d/dλ of the line above
  return {g, dg, d2g};
}

}  // namespace

// ---------------------------------------------------------------------------------------
// MuscleLaw
// ---------------------------------------------------------------------------------------

MuscleLaw::MuscleLaw(const MuscleParams& params, double alpha) : params_(params), alpha_(alpha) {
  params_.validate();
  if (!std::isfinite(alpha) || alpha < 0.0 || alpha > 1.0) {
    std::ostringstream os;
    os.precision(17);
    os << "activation alpha must be in [0, 1] (got " << alpha << ")";
    throw elbow::InputError(os.str());
  }
  // Ψ_act(λ) = S_max ∫_1^λ f/s ds = S_max [G(λ) - G(1)]: the constant makes Ψ_act(1) = 0.
  G_at_one_ = log_integral_fl(params_, 1.0);
}

double MuscleLaw::fibre_stretch(const TissuePoint& point, const Mat3& C) const {
  const double lambda_s = 1.0 + point.gamma_M * (params_.fibre_slack_M - 1.0);  // docs/model.md §4
  return lambda_s * std::sqrt(point.a0.dot(C * point.a0));
}

namespace {

// With engineering shear strains, D_IJ = ℂ_ijkl for I = (ij), J = (kl) exactly when ℂ has
// minor symmetries (the shear factor 2 of E_v absorbs ℂ_ijkl + ℂ_ijlk). So every tensor
// below is written in its minor-symmetric form and copied entry by entry.
// (A ⊙ A)_ijkl = ½ (A_ik A_jl + A_il A_jk); ∂C⁻¹/∂C = -C⁻¹ ⊙ C⁻¹ in minor-symmetric form.
void add_odot(Mat6& D, double a, const Mat3& A) {
  for (int I = 0; I < 6; ++I) {
    const int i = voigt_i[I], j = voigt_j[I];
    for (int J = 0; J < 6; ++J) {
      const int k = voigt_i[J], l = voigt_j[J];
      D(I, J) += a * 0.5 * (A(i, k) * A(j, l) + A(i, l) * A(j, k));
    }
  }
}

bool admissible_point(const TissuePoint& pt) {
  return std::isfinite(pt.gamma_M) && pt.gamma_M >= 0.0 && pt.gamma_M <= 1.0 &&
         (pt.gamma_ST == 0 || pt.gamma_ST == 1) && std::abs(pt.a0.squaredNorm() - 1.0) <= 1e-8;
}

}  // namespace

MaterialResponse MuscleLaw::evaluate(const TissuePoint& point, const Mat3& C, EvaluationRequest request) const {
  if (!admissible_point(point)) {
    std::ostringstream os;
    os.precision(17);
    os << "tissue point must have gamma_M in [0,1], gamma_ST in {0,1} and a unit a0 (got gamma_M="
       << point.gamma_M << ", gamma_ST=" << point.gamma_ST << ", |a0|=" << point.a0.norm() << ")";
    throw elbow::InputError(os.str());
  }
  const MuscleParams& p = params_;
  MaterialResponse r;

  const double I3 = C.determinant();
  if (!(I3 > 0.0) || !std::isfinite(I3)) {
    // Inadmissible state (inverted element, Newton overshoot): flag it with NaN so the caller
    // can cut the step; throwing from inside an assembly loop would be harder to recover.
    const double nan = std::nan("");
    r.psi_MPa = nan;
    r.S.setConstant(nan);
    r.D.setConstant(nan);
    r.S_iso = r.S_passive = r.S_active = r.S;
    r.fibre_stretch = nan;
    return r;
  }

  // Tissue mixture of the stiffnesses (paper eq. 15, docs/model.md §3).
  const double gM = point.gamma_M;
  const double c1 = gM * p.c1_M_MPa + (1.0 - gM) * p.c1_T_MPa;
  const double c2 = gM * p.c2_M_MPa + (1.0 - gM) * p.c2_T_MPa;
  const double c3 = gM * p.c3_M_MPa + (1.0 - gM) * p.c3_T_MPa;
  const double c4 = gM * p.c4_M + (1.0 - gM) * p.c4_T;

  // --- Isochoric Mooney–Rivlin, Ψ(I1, I2, I3) = c1 (I1 I3^-1/3 - 3) + c2 (I2 I3^-2/3 - 3)
  // (docs/model.md §3, plus sign). S = 2 Σ ψ_a ∂I_a/∂C and ℂ = 4 Σ ψ_ab ∂I_a⊗∂I_b + 4 Σ ψ_a ∂²I_a
  // (Holzapfel ch. 6), valid for any J.
  const Mat3 Id = Mat3::Identity();
  const Mat3 Ci = C.inverse();
  const double I1 = C.trace();
  const double I2 = 0.5 * (I1 * I1 - (C * C).trace());
  const double i3_13 = std::cbrt(1.0 / I3);  // I3^(-1/3)
  const double i3_23 = i3_13 * i3_13;
  const double psi1 = c1 * i3_13;
  const double psi2 = c2 * i3_23;
  const double psi3 = -(c1 * I1 * i3_13 + 2.0 * c2 * I2 * i3_23) / (3.0 * I3);
  const double psi13 = -c1 * i3_13 / (3.0 * I3);
  const double psi23 = -2.0 * c2 * i3_23 / (3.0 * I3);
  const double psi33 = (4.0 * c1 * I1 * i3_13 + 10.0 * c2 * I2 * i3_23) / (9.0 * I3 * I3);

  const Mat3 dI2 = I1 * Id - C;  // ∂I2/∂C (Holzapfel ch. 2)
  const Mat3 dI3 = I3 * Ci;      // ∂I3/∂C (Holzapfel ch. 2)
  r.S_iso = 2.0 * (psi1 * Id + psi2 * dI2 + psi3 * dI3);

  Mat6 D_iso = Mat6::Zero();
  if (request.tangent) {
    const Vec6 vI = to_voigt(Id), v2 = to_voigt(dI2), v3 = to_voigt(dI3), vCi = to_voigt(Ci);
    D_iso = 4.0 * (psi13 * (vI * v3.transpose() + v3 * vI.transpose()) +
                   psi23 * (v2 * v3.transpose() + v3 * v2.transpose()) + psi33 * (v3 * v3.transpose()));
    // ∂²I2/∂C∂C = I⊗I - 𝕀 and ∂²I3/∂C∂C = I3 (C⁻¹⊗C⁻¹ - C⁻¹⊙C⁻¹) (Holzapfel ch. 6).
    D_iso += 4.0 * psi2 * (vI * vI.transpose());
    D_iso.diagonal() -= 4.0 * psi2 * (Vec6() << 1.0, 1.0, 1.0, 0.5, 0.5, 0.5).finished();
    D_iso += 4.0 * psi3 * I3 * (vCi * vCi.transpose());
    add_odot(D_iso, -4.0 * psi3 * I3, Ci);
  }

  r.psi_MPa = c1 * (I1 * i3_13 - 3.0) + c2 * (I2 * i3_23 - 3.0);  // docs/model.md §3

  // --- Fibre part through λ = λ_s sqrt(I4) (docs/model.md §4):
  // S_f = (λ_s²/λ) g'(λ) M and ℂ_f = λ_s⁴ (g''/λ² - g'/λ³) M⊗M (chain rule, dλ/dI4 = λ_s²/(2λ)).
  const double lambda_s = 1.0 + gM * (p.fibre_slack_M - 1.0);  // docs/model.md §4
  const double I4 = point.a0.dot(C * point.a0);
  const double lambda = lambda_s * std::sqrt(I4);
  r.fibre_stretch = lambda;
  const Mat3 M = point.a0 * point.a0.transpose();
  const Vec6 vM = to_voigt(M);
  const double lp2 = lambda_s * lambda_s;

  // Paper eq. 13, with the connective tissue in parallel (docs/model.md §4).
  const double w_pas = (1.0 - point.gamma_ST) * (1.0 - p.connective_share_M * gM);
  const double w_act = w_pas * alpha_ * gM;              // paper eq. 13
  Mat6 D_fib = Mat6::Zero();
  if (w_pas != 0.0) {
    const Fibre3 g = passive_fibre(c3, c4, lambda, request.energy);
    r.S_passive = (w_pas * lp2 * g.dg / lambda) * M;
    D_fib += (w_pas * lp2 * lp2 * (g.d2g / (lambda * lambda) - g.dg / (lambda * lambda * lambda))) *
             (vM * vM.transpose());
    r.psi_MPa += w_pas * g.g;
  }
  if (w_act != 0.0 && p.S_max_MPa != 0.0) {
    // dΨ_act/dλ = S_max f/λ (docs/model.md §3); Ψ_act = S_max ∫_1^λ f/s ds (energy up to a constant).
    const FL fl = force_length(p, lambda);
    const double dg = p.S_max_MPa * fl.f / lambda;
    const double d2g = p.S_max_MPa * fl.df / lambda - dg / lambda;
    r.S_active = (w_act * lp2 * dg / lambda) * M;
    D_fib += (w_act * lp2 * lp2 * (d2g / (lambda * lambda) - dg / (lambda * lambda * lambda))) *
             (vM * vM.transpose());
    if (request.energy) r.psi_MPa += w_act * p.S_max_MPa * (log_integral_fl(p, lambda) - G_at_one_);
  }

  r.S = r.S_iso + r.S_passive + r.S_active;
  r.D = D_iso + D_fib;
  // Outputs not asked for are NaN rather than zero, so a caller cannot use them by mistake.
  if (!request.energy) r.psi_MPa = std::nan("");
  if (!request.tangent) r.D.setConstant(std::nan(""));
  return r;
}

// ---------------------------------------------------------------------------------------
// Uniaxial fibre stress
// ---------------------------------------------------------------------------------------

UniaxialStress uniaxial_fibre_stress(const MuscleLaw& law, const TissuePoint& point, double stretch) {
  if (!std::isfinite(stretch) || stretch <= 0.0) {
    std::ostringstream os;
    os.precision(17);
    os << "stretch must be finite and > 0 (got " << stretch << ")";
    throw elbow::InputError(os.str());
  }
  TissuePoint pt = point;
  pt.a0 = Vec3::UnitX();  // the load axis is the fibre axis by definition here
  const double L = stretch;
  const double lat = 1.0 / std::sqrt(L);
  const Vec3 Fd(L, lat, lat);  // F = diag(L, L^-1/2, L^-1/2), J = 1
  const Mat3 C = Fd.cwiseProduct(Fd).asDiagonal();
  const MaterialResponse r = law.evaluate(pt, C);
  // σ = F S Fᵀ / J; the pressure fixed by σ22 = 0 is common to all parts, so each part's
  // fibre stress is its own σ11 - σ22 and the parts add up (σ is linear in S).
  auto fibre_sigma = [&](const Mat3& S) { return Fd(0) * Fd(0) * S(0, 0) - Fd(1) * Fd(1) * S(1, 1); };
  UniaxialStress u{};
  u.stretch = L;
  u.sigma_iso_MPa = fibre_sigma(r.S_iso);
  u.sigma_passive_MPa = fibre_sigma(r.S_passive);
  u.sigma_active_MPa = fibre_sigma(r.S_active);
  u.sigma_total_MPa = u.sigma_iso_MPa + u.sigma_passive_MPa + u.sigma_active_MPa;
  return u;
}

}  // namespace elbow::fe
