#pragma once
// Shared set-ups of the FE solver tests: roller-supported blocks pulled along z, the
// whole-boundary node set, uniform fibres.
#include <algorithm>
#include <vector>

#include "fe_core/mesh.hpp"
#include "fe_core/static_solver.hpp"

namespace elbow::fe::fixtures {

inline void set_uniform_fibres(Mesh& mesh, const Vec3& a0) {
  for (auto& t : mesh.tissue)
    for (auto& f : t.fibre) f = a0.normalized();
}

// Every node on the outer surface of a structured mesh, sorted, once each.
inline std::vector<int> boundary_nodes(const Mesh& mesh) {
  std::vector<int> nodes;
  for (GridFace f : {GridFace::xi_min, GridFace::xi_max, GridFace::eta_min, GridFace::eta_max, GridFace::zeta_min,
                     GridFace::zeta_max})
    for (int n : mesh.face_nodes(f)) nodes.push_back(n);
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

// Rollers on x = 0, y = 0, z = 0 and on the top face z = L_z, which the load moves along z:
// laterally free, so a homogeneous block is in uniaxial tension. The last set is the top.
inline std::vector<DirichletSet> roller_supports(const Mesh& mesh) {
  return {{mesh.face_nodes(GridFace::xi_min), {true, false, false}},
          {mesh.face_nodes(GridFace::eta_min), {false, true, false}},
          {mesh.face_nodes(GridFace::zeta_min), {false, false, true}},
          {mesh.face_nodes(GridFace::zeta_max), {false, false, true}}};
}

// Load path for roller_supports: the top face goes to stretch·L_z and the activation
// ramps to alpha, both linearly in s ∈ [0, 1].
inline LoadFunction roller_stretch_load(const MuscleParams& params, double stretch, double alpha) {
  return [=](double s) {
    const double l = 1.0 + s * (stretch - 1.0);
    return Load{{identity_map(), identity_map(), identity_map(), [l](const Vec3& X) { return Vec3(X[0], X[1], l * X[2]); }},
                MuscleLaw(params, s * alpha)};
  };
}

}  // namespace elbow::fe::fixtures
