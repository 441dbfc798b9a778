#pragma once
// Muscle–tendon mixture law (docs/model.md §3–4): isochoric Mooney–Rivlin + Markert passive
// fibre + Hatze/Günther active fibre, blended by the tissue fractions gamma^M, gamma^ST.
//
// Stateless: MuscleParams is a plain struct validated once (MuscleLaw's constructor);
// evaluate() maps (tissue point, C) to energy, PK2 stress and material tangent.
// The incompressibility term -p (J - 1) is NOT part of the material: the mixed element
// adds it, so S here is the constitutive part only.
//
// Voigt convention (used by every kernel): index order 11, 22, 33, 12, 23, 13.
//   S_v = [S11, S22, S33, S12, S23, S13],  E_v = [E11, E22, E33, 2E12, 2E23, 2E13],
//   with E = (C - I)/2, and the tangent D satisfies dS_v = D dE_v (D = 2 dS/dC, symmetric).
#include <Eigen/Dense>

namespace elbow::fe {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Voigt index pairs in the order above, shared by every kernel.
inline constexpr int voigt_i[6] = {0, 1, 2, 0, 1, 0};
inline constexpr int voigt_j[6] = {0, 1, 2, 1, 2, 2};
// A symmetric tensor as a stress-like Voigt vector (no factor 2 on the shears).
inline Vec6 to_voigt(const Mat3& A) { return {A(0, 0), A(1, 1), A(2, 2), A(0, 1), A(1, 2), A(0, 2)}; }

// Table 1 of the paper (MPa unless noted) plus the fibre slack and connective-tissue share of
// docs/model.md §4.
struct MuscleParams {
  double c1_M_MPa, c2_M_MPa, c3_M_MPa, c4_M;  // muscle tissue
  double c1_T_MPa, c2_T_MPa, c3_T_MPa, c4_T;  // tendon tissue
  double dW_asc, dW_desc, nu_asc, nu_desc;    // force–length width/steepness
  double lambda_opt;                          // optimal fibre stretch
  double S_max_MPa;                           // maximal active stress
  // λ_s of muscle tissue: λ = λ_s(γM) sqrt(I4), λ_s(γM) = 1 + γM (λ_s − 1) (docs/model.md §4); below 1
  // the fibres start slack in the stress-free mesh.
  double fibre_slack_M = 1.0;
  // Share s of muscle tissue that is isotropic connective tissue in parallel with the fibres
  // (docs/model.md §4): the fibre terms weigh (1 − s γM), the matrix is everywhere.
  double connective_share_M = 0.0;

  static MuscleParams biceps();   // Table 1, biceps column, no slack, no connective share
  static MuscleParams triceps();  // Table 1, triceps column, no slack, no connective share
  // Throws elbow::InputError naming the first offending parameter.
  void validate() const;
};

// What the material needs to know of a material point (no element, no DoFs).
struct TissuePoint {
  double gamma_M = 1.0;  // 1 muscle, 0 tendon, in between: transition zone
  int gamma_ST = 0;      // 1: other isotropic soft tissue (fat), 0 otherwise
  Vec3 a0{1.0, 0.0, 0.0};  // unit fibre direction in the reference configuration
};

// Energy, stress and tangent split by contribution; the totals are what kernels use.
struct MaterialResponse {
  double psi_MPa = 0.0;   // total energy density Ψ_iso + (1-γST)(1 - s γM)(Ψ_pas + α γM Ψ_act)
  Mat3 S = Mat3::Zero();  // total constitutive PK2 stress (MPa)
  Mat6 D = Mat6::Zero();  // total tangent in Voigt form (MPa), dS_v = D dE_v
  // Contributions with their mixture weights included: S_passive carries w = (1-γST)(1 - s γM),
  // S_active carries w α γM, so S = S_iso + S_passive + S_active.
  Mat3 S_iso = Mat3::Zero(), S_passive = Mat3::Zero(), S_active = Mat3::Zero();
  double fibre_stretch = 1.0;  // λ = λ_s(γM) sqrt(I4)
};

// What evaluate() computes. The element needs neither the energy (its active part is a
// numerical integral of the force–length curve) nor, in residual-only passes, the tangent.
struct EvaluationRequest {
  bool energy = true;   // false: psi_MPa is NaN
  bool tangent = true;  // false: D is NaN
};

class MuscleLaw {
 public:
  // Validates params and alpha (alpha in [0,1], finite); throws elbow::InputError.
  MuscleLaw(const MuscleParams& params, double alpha);

  // C: right Cauchy–Green tensor (symmetric, det > 0). Also valid for J != 1.
  // det C <= 0 or non-finite: every output is NaN (no throw, so Newton can cut the step).
  // gamma_M outside [0,1], gamma_ST not 0/1 or |a0| != 1 (1e-8): throws elbow::InputError.
  MaterialResponse evaluate(const TissuePoint& point, const Mat3& C, EvaluationRequest request = {}) const;

  // Fibre stretch λ_s(γM) sqrt(a0·C a0) without the full evaluation.
  double fibre_stretch(const TissuePoint& point, const Mat3& C) const;

  const MuscleParams& params() const { return params_; }
  double alpha() const { return alpha_; }

 private:
  MuscleParams params_;
  double alpha_;
  double G_at_one_ = 0.0;  // ∫_{λ_opt}^{1} f(s)/s ds, fixes Ψ_act(1) = 0 (computed once in the ctor)
};

// Uniaxial, laterally free, incompressible response along the fibre (for `elbow material`
// and Fig. 1): F = diag(L, L^-1/2, L^-1/2) with a0 = e1, pressure from σ22 = σ33 = 0.
// Computed from the 3D law above, not from a separate 1D formula.
struct UniaxialStress {
  double stretch;
  double sigma_iso_MPa, sigma_passive_MPa, sigma_active_MPa, sigma_total_MPa;
};
UniaxialStress uniaxial_fibre_stress(const MuscleLaw& law, const TissuePoint& point, double stretch);

}  // namespace elbow::fe
