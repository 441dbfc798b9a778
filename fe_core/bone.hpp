#pragma once
// Rigid bones as signed-distance fields φ (mm, negative inside) with gradient and Hessian
// (docs/model.md §5–6). Contact reads only evaluate(): the gap −φ, the outward normal ∇φ and the
// curvature H_φ that enters the consistent tangent.
//
// Composite shapes (the humerus) join their pieces by a C² polynomial smooth minimum of
// compact support: φ is the exact distance to a piece wherever the other pieces are at
// least the blend length k farther, and C² (gradient and Hessian continuous) everywhere
// away from the pieces' axes. Inside the blend bands |∇φ| dips below 1 (docs/contact.md).
// Frame of docs/model.md §1: humerus along +z, hinge axis e_x, anterior +y.
#include <span>

#include <Eigen/Dense>

namespace elbow::fe {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct SdfSample {
  double phi = 0.0;             // signed distance (mm), negative inside the bone
  Vec3 grad = Vec3::Zero();     // ∇φ: outward unit normal near the surface
  Mat3 hess = Mat3::Zero();     // H_φ (1/mm)
};

class RigidBone {
 public:
  virtual ~RigidBone() = default;
  virtual SdfSample evaluate(const Vec3& x_mm) const = 0;
};

// Half-space behind a plane: the bone is on the side opposite to the normal.
class PlaneBone final : public RigidBone {
 public:
  PlaneBone(const Vec3& point_mm, const Vec3& outward_normal);
  SdfSample evaluate(const Vec3& x_mm) const override;

 private:
  Vec3 point_mm_, normal_;
};

// Infinite circular cylinder.
class CylinderBone final : public RigidBone {
 public:
  CylinderBone(const Vec3& axis_point_mm, const Vec3& axis_direction, double radius_mm);
  SdfSample evaluate(const Vec3& x_mm) const override;

 private:
  Vec3 axis_point_mm_, axis_;
  double radius_mm_;
};

// Smooth union / intersection, folded pairwise: for two pieces with h = max(k − |a − b|, 0)/k,
// smooth_min = min(a, b) − (k/6) h³ and smooth_max = max(a, b) + (k/6) h³, with exact
// gradient and Hessian. k (mm) is the width of the blend band; the join departs from the
// sharp min/max by at most k/6 per fold.
SdfSample smooth_min(std::span<const SdfSample> pieces, double k_mm);
SdfSample smooth_max(std::span<const SdfSample> pieces, double k_mm);

// Primitive fields used by composite bones.
SdfSample cylinder_sdf(const Vec3& x_mm, const Vec3& axis_point_mm, const Vec3& unit_axis, double radius_mm);
// Finite cylinder centred at centre_mm, flat ends at ±half_length along the axis, rims
// rounded by smooth_max with blend length k_mm.
SdfSample rounded_cylinder_sdf(const Vec3& x_mm, const Vec3& centre_mm, const Vec3& unit_axis, double radius_mm,
                               double half_length_mm, double k_mm);

// Parametric humerus (docs/model.md §6). Defaults are the anatomical starting numbers.
struct HumerusParams {
  // Shaft: rounded cylinder along +z. Its lower end sits inside the articular cylinder so
  // the two pieces overlap and the blend forms a fillet, not a neck.
  double shaft_radius_mm = 9.5;
  double shaft_bottom_z_mm = 0.0;
  double shaft_top_z_mm = 290.0;
  // Distal articular region (trochlea + capitulum): rounded cylinder on the hinge axis.
  double articular_radius_mm = 12.0;
  double articular_half_length_mm = 28.0;
  // Epicondyles: a thinner rounded cylinder on the hinge axis, reaching ±half_width.
  bool epicondyles = true;
  double epicondyle_half_width_mm = 31.0;
  double epicondyle_radius_mm = 6.0;
  // Blend band width of every join and rim (k of smooth_min/smooth_max): a right-angled
  // crease is filled k/6 deep over a band where the two surfaces are within k.
  double blend_mm = 4.0;

  // Throws elbow::InputError naming the first offending parameter.
  void validate() const;
};

class HumerusBone final : public RigidBone {
 public:
  explicit HumerusBone(const HumerusParams& params);  // validates
  SdfSample evaluate(const Vec3& x_mm) const override;
  const HumerusParams& params() const { return params_; }

 private:
  HumerusParams params_;
};

}  // namespace elbow::fe
