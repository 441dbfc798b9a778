#include "model/line_of_action.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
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

// Inside or on the cylinder: no tangent from there, so no wrapped path.
bool inside(const Vec3& p, const WrapCylinder& w) { return (p.tail<2>() - w.centre_mm).norm() <= w.radius_mm; }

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
    if (inside(A, *w) || inside(B, *w)) {
      s.valid = false;
      return s;
    }
  }
  const PlanarPath planar = planar_path(A.tail<2>(), B.tail<2>(), w);
  const double dx = B.x() - A.x();
  const double middle = std::hypot(planar.length, dx);  // helix on the unrolled surface: √(s² + Δx²)
  if (middle < kCoincidentMm) {  // A = B: the segment has no direction, its lever arm is 0/0
    s.valid = false;
    return s;
  }
  s.wrapped = planar.wrapped;
  s.wrap_angle_rad = planar.arc_rad;
  s.length_mm = (A - path.origin_mm).norm() + middle + (P - B).norm();  // O→A and B→P move rigidly: constant
  // dB/dθ = e_x × B = (0, −B_z, B_y); a shortest path's length changes by its unit end tangent
  // dotted into the end's motion, and Δx is constant: dL/dθ = (s/L) t·(e_x × B). docs/model.md §2: l = −dL/dθ.
  const Vec2 motion(-B.z(), B.y());
  s.lever_arm_mm = -(planar.length / middle) * planar.end_tangent.dot(motion);
  return s;
}

double min_axis_distance_mm(const Vec3& p, const Eigen::Vector2d& c, double reference_angle_deg, double lo_deg,
                            double hi_deg, double* at_deg) {
  const Vec2 q = p.tail<2>();
  // R_x(φ) turns (y, z) counter-clockwise by φ: the point's polar angle is ψ₀ + (θ − θ₀).
  const auto distance_at = [&](double th) {
    const Eigen::Rotation2Dd turn((th - reference_angle_deg) * M_PI / 180.0);
    return (turn * q - c).norm();
  };
  double best = distance_at(lo_deg), best_at = lo_deg;
  if (const double d = distance_at(hi_deg); d < best) best = d, best_at = hi_deg;
  if (q.norm() > 0.0 && c.norm() > 0.0) {
    // Closest where ψ(θ) = angle of c (mod 360°): then |q − c| = |ρ − |c||.
    const double delta = (angle_of(c) - angle_of(q)) * 180.0 / M_PI;  // θ − θ₀ there, mod 360
    const double k = std::ceil((lo_deg - reference_angle_deg - delta) / 360.0);
    const double th = reference_angle_deg + delta + 360.0 * k;
    if (th <= hi_deg) {
      const double d = std::abs(q.norm() - c.norm());
      if (d < best) best = d, best_at = th;
    }
  }
  if (at_deg) *at_deg = best_at;
  return best;
}

double min_cylinder_clearance_mm(const MusclePath& path, double reference_angle_deg, double lo_deg, double hi_deg,
                                 double* at_deg, std::string* which) {
  double best = std::numeric_limits<double>::infinity();
  if (!path.line.wrap) return best;
  const WrapCylinder& w = *path.line.wrap;
  const auto consider = [&](const Vec3& p, const char* name) {
    double at;
    const double d = min_axis_distance_mm(p, w.centre_mm, reference_angle_deg, lo_deg, hi_deg, &at) - w.radius_mm;
    if (d < best) {
      best = d;
      if (at_deg) *at_deg = at;
      if (which) *which = name;
    }
  };
  if (path.line.forearm_via_mm) consider(*path.line.forearm_via_mm, "forearm_via_mm");
  consider(path.insertion_mm, "insertion");
  return best;
}

std::optional<PathProblem> check_path(const MusclePath& path, double reference_angle_deg, double lo_deg, double hi_deg) {
  const LineOfAction& line = path.line;
  char at[64];
  const auto theta_text = [&](double th) {
    std::snprintf(at, sizeof at, "%.2f deg", th);
    return std::string(at);
  };
  const std::string range = ", theta " + std::to_string(int(std::lround(lo_deg))) + ".." +
                            std::to_string(int(std::lround(hi_deg))) + " deg)";
  if (line.wrap) {
    const WrapCylinder& w = *line.wrap;
    if (inside(path.origin_mm, w)) return PathProblem{"wrap_radius_mm", "the wrap cylinder contains the origin centroid"};
    if (line.humerus_via_mm && inside(*line.humerus_via_mm, w))
      return PathProblem{"humerus_via_mm", "lies inside the wrap cylinder"};
    double th;
    std::string which;
    if (min_cylinder_clearance_mm(path, reference_angle_deg, lo_deg, hi_deg, &th, &which) <= 0.0)
      return which == "forearm_via_mm"
                 ? PathProblem{"forearm_via_mm", "enters the wrap cylinder (deepest at theta = " + theta_text(th) + range}
                 : PathProblem{"wrap_radius_mm", "the insertion centroid enters the wrap cylinder (deepest at theta = " + theta_text(th) + range};
  }
  if (line.humerus_via_mm && (*line.humerus_via_mm - path.origin_mm).norm() < kCoincidentMm)
    return PathProblem{"humerus_via_mm", "coincides with the origin centroid"};
  if (line.forearm_via_mm && (*line.forearm_via_mm - path.insertion_mm).norm() < kCoincidentMm)
    return PathProblem{"forearm_via_mm", "coincides with the insertion centroid"};
  // The segment that changes length: its humerus end A against its forearm end B turning with θ.
  const Vec3 A = line.humerus_via_mm ? *line.humerus_via_mm : path.origin_mm;
  const Vec3 B = line.forearm_via_mm ? *line.forearm_via_mm : path.insertion_mm;
  double th;
  const double planar = min_axis_distance_mm(B, A.tail<2>(), reference_angle_deg, lo_deg, hi_deg, &th);
  if (std::hypot(planar, B.x() - A.x()) < kCoincidentMm) {
    const std::string a = line.humerus_via_mm ? "the humerus via point" : "the origin centroid";
    if (line.forearm_via_mm) return PathProblem{"forearm_via_mm", "meets " + a + " (at theta = " + theta_text(th) + range};
    if (line.humerus_via_mm) return PathProblem{"humerus_via_mm", "meets the insertion centroid (at theta = " + theta_text(th) + range};
    return PathProblem{"", "the insertion centroid meets the origin centroid (at theta = " + theta_text(th) + range};
  }
  return std::nullopt;
}

}  // namespace elbow::model
