#include "model/muscle_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/errors.hpp"

namespace elbow::model {
namespace {

// C¹ ramp from 0 at a to 1 at b.
double smoothstep(double a, double b, double s) {
  if (b <= a) return s >= b ? 1.0 : 0.0;
  const double t = std::clamp((s - a) / (b - a), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// The tissue of one point, and the side of the pennation plane its fibres lean to.
struct PointZone {
  double gamma_M = 1.0;
  int gamma_ST = 0;
  double gamma_M_fibre = 1.0;  // γ^M of the zone along the length, which scales the pennation angle
  double pennation_side = 0.0;  // +1 medial, −1 lateral, 0 on the central band
};

// The tissue of a point at s along the body, given whether it lies in the central band across
// (where the fat between the proximal heads is) and in the aponeurosis row within it.
PointZone zone_of(const MuscleGeometry& g, double s, bool centre_band, bool aponeurosis_row, double pennation_side) {
  PointZone z;
  z.gamma_M = z.gamma_M_fibre = muscle_fraction_at(g, s);
  if (centre_band && s < g.head_split_fraction) {
    z.gamma_ST = 1;  // fat between the proximal heads, muscle's c1, c2 (docs/model.md §3)
    z.gamma_M = 1.0;
  } else if (g.aponeurosis && aponeurosis_row) {
    z.gamma_M = std::min(z.gamma_M, 0.99);  // docs/model.md §6: aponeurosis row
  }
  z.pennation_side = pennation_side;
  return z;
}

// Files without `tissue_zones` (written before the zones were evaluated per Gauss point): the
// zones are sampled at the element's centre and follow the mesh:
// the fat and the aponeurosis are its central column / row of elements, whatever their width.
PointZone element_zone(const MuscleGeometry& g, int e1, int e2, double s_centre) {
  const int n1 = g.cells[0], n2 = g.cells[1], mid1 = n1 / 2, mid2 = n2 / 2;
  const bool centre_column = n1 % 2 == 1 && e1 == mid1;
  return zone_of(g, s_centre, centre_column, centre_column && (n2 % 2 == 0 || e2 == mid2),
                 e1 < mid1 ? 1.0 : (e1 > mid1 || n1 % 2 == 0 ? -1.0 : 0.0));
}

// The zones as regions of the body's logical coordinates (r1 medial–lateral, r2 depth, s along,
// each in [0, 1]), so that they stay put under refinement: the fat between the proximal heads
// and the aponeurosis are the central third across (the central element of the default 3-cell
// section, docs/model.md §6), and γ^M follows its smooth ramp along s.
PointZone zone_at(const MuscleGeometry& g, double r1, double r2, double s) {
  constexpr double third = 1.0 / 3.0;
  const bool centre_band = std::abs(r1 - 0.5) < 0.5 * third;
  return zone_of(g, s, centre_band, centre_band && std::abs(r2 - 0.5) < 0.5 * third,
                 centre_band ? 0.0 : (r1 < 0.5 ? 1.0 : -1.0));
}

}  // namespace

Vec3 muscle_centreline(const MuscleGeometry& g, double s) {
  // Quadratic Bézier: (1−s)² O + 2s(1−s) C + s² P.
  return (1 - s) * (1 - s) * g.origin_mm + 2 * s * (1 - s) * g.belly_control_mm + s * s * g.insertion_mm;
}

double body_position_at(const MuscleGeometry& g, double u) {
  if (g.cells_along_zones.empty()) return u;
  // Each zone segment [s_i, s_i+1] holds its own count of equal elements, so every zone
  // boundary is an element face, on this mesh and on every uniform refinement of it.
  const std::vector<double> s = zone_segments(g);
  const double n = g.cells[2];
  double first = 0.0;  // elements before segment i
  for (std::size_t i = 0; i + 1 < s.size(); ++i) {
    const double count = g.cells_along_zones[i];
    if (u * n <= first + count || i + 2 == s.size())
      return s[i] + std::clamp((u * n - first) / count, 0.0, 1.0) * (s[i + 1] - s[i]);
    first += count;
  }
  return u;
}

double muscle_fraction_at(const MuscleGeometry& g, double s) {
  const double a = g.origin_tendon_fraction, b = 1.0 - g.insertion_tendon_fraction, t = g.transition_fraction;
  return smoothstep(a, a + t, s) * (1.0 - smoothstep(b - t, b, s));
}

MuscleMesh build_muscle_mesh(const MuscleGeometry& g) {
  if (const std::string why = cells_along_zones_error(g); !why.empty())
    throw InputError("muscle mesh: cells_along_zones: " + why);
  fe::SweptBodySpec spec;
  // The swept map's third coordinate is the logical u; the body's own position along is s(u).
  spec.centreline = [&g](double u) { return muscle_centreline(g, body_position_at(g, u)); };
  // The section swells from the tendon size to the belly size with the same zones as γ^M,
  // widened by a sine so the belly is spindle-shaped rather than a cylinder.
  spec.half_axes_mm = [&g](double u) {
    const double s = body_position_at(g, u);
    const double w = std::sqrt(muscle_fraction_at(g, s)) * (0.6 + 0.4 * std::sin(M_PI * s));
    return Eigen::Vector2d(g.tendon_half_axes_mm[0] + w * (g.belly_half_axes_mm[0] - g.tendon_half_axes_mm[0]),
                           g.tendon_half_axes_mm[1] + w * (g.belly_half_axes_mm[1] - g.tendon_half_axes_mm[1]));
  };
  spec.reference_normal = Vec3::UnitX();  // first section axis medial → lateral
  spec.n_cells = g.cells;
  MuscleMesh out;
  out.mesh = fe::swept_mesh(spec);
  fe::Mesh& mesh = out.mesh;

  const int n1 = g.cells[0], n2 = g.cells[1], n3 = g.cells[2];
  const fe::GaussRule27& rule = fe::gauss_rule27();
  const double pennation = g.pennation_deg * M_PI / 180.0;
  const bool per_point = g.tissue_zones == TissueZones::gauss_points;
  for (int e3 = 0; e3 < n3; ++e3)
    for (int e2 = 0; e2 < n2; ++e2)
      for (int e1 = 0; e1 < n1; ++e1) {
        fe::ElementTissue& t = mesh.tissue[mesh.element(e1, e2, e3)];
        const fe::Mat27x3 Xe = mesh.element_coordinates(mesh.element(e1, e2, e3));
        const PointZone element =
            per_point ? PointZone{} : element_zone(g, e1, e2, body_position_at(g, (e3 + 0.5) / n3));
        for (int q = 0; q < fe::n_gauss_points; ++q) {
          // Logical coordinates of the point: the swept map puts the nodes at uniform logical
          // positions, and Q2 reproduces a linear field, so this is exact; s(u) is linear within
          // an element too, since its kinks lie on element faces.
          const Vec3& xi = rule.xi[q];
          const PointZone z =
              per_point ? zone_at(g, (e1 + 0.5 * (1 + xi[0])) / n1, (e2 + 0.5 * (1 + xi[1])) / n2,
                                  body_position_at(g, (e3 + 0.5 * (1 + xi[2])) / n3))
                        : element;
          t.gamma_M[q] = z.gamma_M;
          t.gamma_ST[q] = z.gamma_ST;
          // Bipennate fibres: rotate the axial fibre about the local depth direction.
          // Pennation is a property of the muscle fibres (docs/model.md §6); the tendons' collagen
          // runs along the axis, so the angle fades with γ^M (inclined tendon fibres would let
          // the tendon stretch by shearing its soft matrix).
          const double angle = z.pennation_side * pennation * z.gamma_M_fibre;
          if (angle == 0.0) continue;
          const Eigen::Matrix3d J0 = Xe.transpose() * rule.dN_dxi[q];
          const Vec3 a = t.fibre[q];
          Vec3 depth = J0.col(1) - J0.col(1).dot(a) * a;
          depth.normalize();
          t.fibre[q] = Eigen::AngleAxisd(angle, depth) * a;
        }
      }
  out.origin_nodes = mesh.face_nodes(fe::GridFace::zeta_min);
  out.insertion_nodes = mesh.face_nodes(fe::GridFace::zeta_max);
  return out;
}

MuscleMesh build_stress_free_mesh(const MuscleGeometry& g, double reference_angle_deg) {
  MuscleGeometry posed = g;
  const double turn = (g.stress_free_angle_deg - reference_angle_deg) * M_PI / 180.0;
  posed.insertion_mm = Eigen::AngleAxisd(turn, Vec3::UnitX()) * g.insertion_mm;
  return build_muscle_mesh(posed);
}

}  // namespace elbow::model
