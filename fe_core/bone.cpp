#include "fe_core/bone.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/errors.hpp"

namespace elbow::fe {

namespace {

Vec3 unit_or_throw(const Vec3& v, const char* what) {
  const double n = v.norm();
  if (!(n > 0.0) || !std::isfinite(n)) throw InputError(std::string(what) + " must be a finite non-zero vector");
  return v / n;
}

SdfSample plane_sdf(const Vec3& x_mm, const Vec3& point_mm, const Vec3& unit_normal) {
  SdfSample s;
  s.phi = unit_normal.dot(x_mm - point_mm);  // distance to the plane along its normal
  s.grad = unit_normal;
  return s;
}

// Cubic polynomial blend of two pieces (σ = −1: min, +1: max): with h = max(k − |a − b|, 0)/k,
// φ = ext(a, b) − σ (k/6) h³. C² (H continuous), and exactly the sharp min/max once the
// pieces differ by k or more, so φ stays a true distance outside the blend band.
SdfSample blend_pair(const SdfSample& a, const SdfSample& b, double k_mm, double sigma) {
  const bool a_wins = sigma * a.phi >= sigma * b.phi;  // the piece the sharp min/max picks
  const SdfSample& win = a_wins ? a : b;
  const SdfSample& lose = a_wins ? b : a;
  const double h = std::max(k_mm - std::abs(a.phi - b.phi), 0.0) / k_mm;
  if (h == 0.0) return win;
  SdfSample out;
  out.phi = win.phi + sigma * (k_mm / 6.0) * h * h * h;  // polynomial smooth min/max
  const double w_lose = 0.5 * h * h;                      // ∂φ/∂φ_lose; ∂φ/∂φ_win = 1 − w_lose
  out.grad = (1.0 - w_lose) * win.grad + w_lose * lose.grad;
  const Vec3 dg = win.grad - lose.grad;
  // ∂²φ/∂φ_i∂φ_j = σ (h/k) [1 −1; −1 1]: the weights change along ∇φ_win − ∇φ_lose.
  out.hess = (1.0 - w_lose) * win.hess + w_lose * lose.hess + (sigma * h / k_mm) * dg * dg.transpose();
  return out;
}

SdfSample blend_fold(std::span<const SdfSample> pieces, double k_mm, double sigma) {
  if (pieces.empty()) throw std::invalid_argument("smooth min/max of no pieces");
  SdfSample out = pieces[0];
  for (std::size_t i = 1; i < pieces.size(); ++i) out = blend_pair(out, pieces[i], k_mm, sigma);
  return out;
}

}  // namespace

SdfSample smooth_min(std::span<const SdfSample> pieces, double k_mm) { return blend_fold(pieces, k_mm, -1.0); }
SdfSample smooth_max(std::span<const SdfSample> pieces, double k_mm) { return blend_fold(pieces, k_mm, 1.0); }

SdfSample cylinder_sdf(const Vec3& x_mm, const Vec3& axis_point_mm, const Vec3& unit_axis, double radius_mm) {
  const Vec3 r = x_mm - axis_point_mm;
  const Vec3 r_perp = r - unit_axis.dot(r) * unit_axis;
  const double rho = r_perp.norm();
  SdfSample s;
  s.phi = rho - radius_mm;  // distance from the axis minus the radius
  if (rho < 1e-12 * radius_mm) {
    // On the axis the normal is undefined; any radial direction keeps φ continuous and
    // the point is a full radius deep, where contact never looks.
    s.grad = unit_axis.unitOrthogonal();
    return s;
  }
  s.grad = r_perp / rho;
  // ∂(r_⊥/ρ)/∂x = (P − n nᵀ)/ρ with P = I − a aᵀ the projector normal to the axis.
  s.hess = (Mat3::Identity() - unit_axis * unit_axis.transpose() - s.grad * s.grad.transpose()) / rho;
  return s;
}

SdfSample rounded_cylinder_sdf(const Vec3& x_mm, const Vec3& centre_mm, const Vec3& unit_axis, double radius_mm,
                               double half_length_mm, double k_mm) {
  const std::array<SdfSample, 3> pieces{cylinder_sdf(x_mm, centre_mm, unit_axis, radius_mm),
                                        plane_sdf(x_mm, centre_mm + half_length_mm * unit_axis, unit_axis),
                                        plane_sdf(x_mm, centre_mm - half_length_mm * unit_axis, -unit_axis)};
  return smooth_max(pieces, k_mm);  // intersection of the infinite cylinder and the slab
}

PlaneBone::PlaneBone(const Vec3& point_mm, const Vec3& outward_normal)
    : point_mm_(point_mm), normal_(unit_or_throw(outward_normal, "plane bone: normal")) {}

SdfSample PlaneBone::evaluate(const Vec3& x_mm) const { return plane_sdf(x_mm, point_mm_, normal_); }

CylinderBone::CylinderBone(const Vec3& axis_point_mm, const Vec3& axis_direction, double radius_mm)
    : axis_point_mm_(axis_point_mm), axis_(unit_or_throw(axis_direction, "cylinder bone: axis")), radius_mm_(radius_mm) {
  if (!(radius_mm > 0.0) || !std::isfinite(radius_mm)) throw InputError("cylinder bone: radius_mm must be positive");
}

SdfSample CylinderBone::evaluate(const Vec3& x_mm) const { return cylinder_sdf(x_mm, axis_point_mm_, axis_, radius_mm_); }

void HumerusParams::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError(std::string("humerus: ") + name + " must be positive");
  };
  positive(shaft_radius_mm, "shaft_radius_mm");
  positive(articular_radius_mm, "articular_radius_mm");
  positive(articular_half_length_mm, "articular_half_length_mm");
  positive(blend_mm, "blend_mm");
  if (!std::isfinite(shaft_bottom_z_mm) || !std::isfinite(shaft_top_z_mm))
    throw InputError("humerus: shaft_bottom_z_mm and shaft_top_z_mm must be finite");
  if (shaft_top_z_mm - shaft_bottom_z_mm < 4.0 * shaft_radius_mm)
    throw InputError("humerus: shaft_top_z_mm must lie at least four shaft radii above shaft_bottom_z_mm");
  if (shaft_radius_mm >= articular_radius_mm)
    throw InputError("humerus: shaft_radius_mm must be smaller than articular_radius_mm");
  // The shaft's lower rim must be buried in the articular cylinder, or the blend would
  // leave a waist (or a gap) between the pieces.
  if (std::hypot(shaft_radius_mm, shaft_bottom_z_mm) >= articular_radius_mm)
    throw InputError("humerus: shaft_bottom_z_mm must put the shaft's lower rim inside the articular cylinder");
  if (articular_half_length_mm <= shaft_radius_mm + 2.0 * blend_mm)
    throw InputError("humerus: articular_half_length_mm must exceed shaft_radius_mm + 2 blend_mm");
  const double smallest = std::min({shaft_radius_mm, articular_radius_mm, epicondyles ? epicondyle_radius_mm : 1e300});
  if (blend_mm >= smallest) throw InputError("humerus: blend_mm must be smaller than every radius");
  if (epicondyles) {
    positive(epicondyle_radius_mm, "epicondyle_radius_mm");
    positive(epicondyle_half_width_mm, "epicondyle_half_width_mm");
    if (epicondyle_radius_mm >= articular_radius_mm)
      throw InputError("humerus: epicondyle_radius_mm must be smaller than articular_radius_mm");
    if (epicondyle_half_width_mm <= articular_half_length_mm)
      throw InputError("humerus: epicondyle_half_width_mm must exceed articular_half_length_mm");
  }
}

HumerusBone::HumerusBone(const HumerusParams& params) : params_(params) { params_.validate(); }

SdfSample HumerusBone::evaluate(const Vec3& x_mm) const {
  const HumerusParams& p = params_;
  const Vec3 ex = Vec3::UnitX(), ez = Vec3::UnitZ();
  const double k = p.blend_mm;
  const Vec3 shaft_centre(0.0, 0.0, 0.5 * (p.shaft_bottom_z_mm + p.shaft_top_z_mm));
  std::array<SdfSample, 3> pieces;
  pieces[0] = rounded_cylinder_sdf(x_mm, shaft_centre, ez, p.shaft_radius_mm,
                                   0.5 * (p.shaft_top_z_mm - p.shaft_bottom_z_mm), k);
  pieces[1] = rounded_cylinder_sdf(x_mm, Vec3::Zero(), ex, p.articular_radius_mm, p.articular_half_length_mm, k);
  int n = 2;
  if (p.epicondyles)
    pieces[n++] = rounded_cylinder_sdf(x_mm, Vec3::Zero(), ex, p.epicondyle_radius_mm, p.epicondyle_half_width_mm, k);
  return smooth_min(std::span<const SdfSample>(pieces.data(), n), k);  // docs/model.md §6: one smooth humerus
}

}  // namespace elbow::fe
