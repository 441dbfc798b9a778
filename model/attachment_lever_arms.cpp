#include "model/attachment_lever_arms.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "common/errors.hpp"
#include "model/muscle_mesh.hpp"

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
  // dP/dθ = e_x × P (rotation about the hinge axis), so dL/dθ = d·(e_x × P)/|d|; docs/model.md §2: l = −dL/dθ.
  return -d.dot(Vec3::UnitX().cross(P)) / d.norm();
}

MusclePath muscle_path(const MuscleConfig& muscle) {
  const AttachmentPoints a = attachment_points(muscle.geometry);
  return {a.origin_mm, a.insertion_mm, muscle.line_of_action.value_or(LineOfAction{})};
}

double path_lever_arm_mm(const MusclePath& path, const std::string& muscle, double reference_angle_deg,
                         double theta_deg) {
  const PathState s = evaluate_path(path, reference_angle_deg, theta_deg);
  if (!s.valid)
    throw InputError("[" + muscle + ".line_of_action]: a path point lies inside the wrap cylinder at theta = " +
                     std::to_string(theta_deg) + " deg");
  return s.lever_arm_mm;
}

eq::LeverArmTable model_lever_arms(const ModelConfig& config, const std::vector<double>& theta_deg) {
  eq::LeverArmTable t;
  t.theta_deg = theta_deg;
  t.forearm_length_mm = config.forearm_length_mm;
  t.source = "model-geometry";
  const MusclePath b = muscle_path(config.biceps), tr = muscle_path(config.triceps);
  for (double th : theta_deg) {
    t.biceps_mm.push_back(path_lever_arm_mm(b, "biceps", config.reference_angle_deg, th));
    t.triceps_mm.push_back(path_lever_arm_mm(tr, "triceps", config.reference_angle_deg, th));
  }
  return t;
}

}  // namespace elbow::model
