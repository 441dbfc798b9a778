#include "tabulate/line_of_action.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace elbow::model {
namespace {

using Vec2 = Eigen::Vector2d;  // (y, z): the plane normal to the hinge axis

struct PlanarPath {
  double length = 0.0;
  Vec2 end_tangent = Vec2::Zero();  // unit direction of the last straight piece, arriving at b
  bool wrapped = false;
  double arc_rad = 0.0;
};

double angle_of(const Vec2& v) { return std::atan2(v.y(), v.x()); }
Vec2 unit_at(double phi) { return {std::cos(phi), std::sin(phi)}; }

double cross(const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); }

// Shortest path from a to b in the y–z plane that stays out of the disc (centre c, radius r);
// a and b lie outside it.
PlanarPath planar_path(const Vec2& a, const Vec2& b, const WrapCylinder* w) {
  const Vec2 d = b - a;
  PlanarPath straight{d.norm(), d.norm() > 0.0 ? Vec2(d / d.norm()) : Vec2::Zero(), false, 0.0};
  if (!w || d.squaredNorm() == 0.0) return straight;
  const Vec2& c = w->centre_mm;
  const double r = w->radius_mm;
  // Closest point of the segment to the axis: the straight line stands unless it cuts the disc.
  const double t = std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  if ((a + t * d - c).norm() >= r) return straight;
  const Vec2 ua = a - c, ub = b - c;
  const double da = ua.norm(), db = ub.norm();
  // Tangent from an external point at distance D touches where the radius makes acos(r/D) with it.
  const double beta_a = std::acos(r / da), beta_b = std::acos(r / db);
  const double tangents = std::sqrt(da * da - r * r) + std::sqrt(db * db - r * r);  // Pythagoras at the tangent points
  // The centre left of a → b: the path bends left round it (counter-clockwise, σ = +1), the
  // shorter side. Chosen from the geometry, not as the shorter of two lengths: next to the
  // tangency the arc is ~0 and a rounding error must not flip it to ~2π on the other side.
  const double sigma = cross(d, c - a) >= 0.0 ? 1.0 : -1.0;
  // Leaving a on the σ-side touches at φ_a + σβ_a; reaching b leaves the circle at φ_b − σβ_b.
  const double phi_a = angle_of(ua) + sigma * beta_a, phi_b = angle_of(ub) - sigma * beta_b;
  // (a, b, c) turn the same way as σ, so the swept angle is in [0, π): reduced to (−π, π], clamped at 0.
  const double arc = std::max(0.0, std::remainder(sigma * (phi_b - phi_a), 2.0 * M_PI));
  const Vec2 last = b - (c + r * unit_at(phi_b));
  return {tangents + r * arc, last / last.norm(), true, arc};  // tangent + arc + tangent
}

}  // namespace

PathState evaluate_path(const MusclePath& path, double reference_angle_deg, double theta_deg) {
  const LineOfAction& line = path.line;
  const Eigen::AngleAxisd turn((theta_deg - reference_angle_deg) * M_PI / 180.0, Vec3::UnitX());
  const Vec3 P = turn * path.insertion_mm;
  const Vec3 A = line.humerus_via_mm ? *line.humerus_via_mm : path.origin_mm;
  const Vec3 B = line.forearm_via_mm ? Vec3(turn * *line.forearm_via_mm) : P;
  PathState s;
  const WrapCylinder* w = line.wrap ? &*line.wrap : nullptr;
  if (w) {
    const auto inside = [&](const Vec3& p) { return (p.tail<2>() - w->centre_mm).norm() <= w->radius_mm; };
    if (inside(A) || inside(B)) {
      s.valid = false;
      return s;
    }
  }
  const PlanarPath planar = planar_path(A.tail<2>(), B.tail<2>(), w);
  const double dx = B.x() - A.x();
  const double middle = std::hypot(planar.length, dx);  // helix on the unrolled surface: √(s² + Δx²)
  s.wrapped = planar.wrapped;
  s.wrap_angle_rad = planar.arc_rad;
  s.length_mm = (A - path.origin_mm).norm() + middle + (P - B).norm();  // O→A and B→P move rigidly: constant
  // dB/dθ = e_x × B = (0, −B_z, B_y); a shortest path's length changes by its unit end tangent
  // dotted into the end's motion, and Δx is constant: dL/dθ = (s/L) t·(e_x × B). MODEL.md §2: l = −dL/dθ.
  const Vec2 motion(-B.z(), B.y());
  s.lever_arm_mm = -(planar.length / middle) * planar.end_tangent.dot(motion);
  return s;
}

}  // namespace elbow::model
