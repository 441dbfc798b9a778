#include "tabulate/attachment_lever_arms.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "tabulate/muscle_mesh.hpp"

namespace elbow::model {
namespace {

Vec3 centroid(const fe::Mesh& mesh, const std::vector<int>& nodes) {
  Vec3 c = Vec3::Zero();
  for (int n : nodes) c += mesh.X[n];
  return c / double(nodes.size());
}

}  // namespace

AttachmentPoints attachment_points(const MuscleGeometry& geometry) {
  const MuscleMesh m = build_muscle_mesh(geometry);
  return {centroid(m.mesh, m.origin_nodes), centroid(m.mesh, m.insertion_nodes)};
}

double tendon_excursion_lever_arm_mm(const AttachmentPoints& a, double reference_angle_deg, double theta_deg) {
  const double turn = (theta_deg - reference_angle_deg) * M_PI / 180.0;
  const Vec3 P = Eigen::AngleAxisd(turn, Vec3::UnitX()) * a.insertion_mm;
  const Vec3 d = P - a.origin_mm;
  // dP/dθ = e_x × P (rotation about the hinge axis), so dL/dθ = d·(e_x × P)/|d|; MODEL.md §2: l = −dL/dθ.
  return -d.dot(Vec3::UnitX().cross(P)) / d.norm();
}

eq::LeverArmTable model_lever_arms(const ModelConfig& config, const std::vector<double>& theta_deg) {
  eq::LeverArmTable t;
  t.theta_deg = theta_deg;
  t.forearm_length_mm = config.forearm_length_mm;
  t.source = "model-geometry";
  const AttachmentPoints b = attachment_points(config.biceps.geometry);
  const AttachmentPoints tr = attachment_points(config.triceps.geometry);
  for (double th : theta_deg) {
    t.biceps_mm.push_back(tendon_excursion_lever_arm_mm(b, config.reference_angle_deg, th));
    t.triceps_mm.push_back(tendon_excursion_lever_arm_mm(tr, config.reference_angle_deg, th));
  }
  return t;
}

}  // namespace elbow::model
