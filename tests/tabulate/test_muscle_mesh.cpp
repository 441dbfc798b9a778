// Tissue zones of the parametric muscles (model/muscle_mesh.cpp). Per Gauss point they are
// regions of the body's own coordinates, so a uniform refinement leaves the tissue where it was;
// per element (files without `tissue_zones`, written before the per-Gauss-point zones) they
// follow the mesh.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "common/errors.hpp"
#include "fe_core/hex27.hpp"
#include "model/model_config.hpp"
#include "model/muscle_mesh.hpp"
#include "model/validate_model.hpp"

using namespace elbow;
using namespace elbow::model;

namespace {

struct ZoneVolumes {
  double total_mm3 = 0, fat_mm3 = 0, aponeurosis_mm3 = 0;
  double muscle_mm3 = 0;  // ∫ γ^M dV outside the fat
};

ZoneVolumes zone_volumes(const MuscleGeometry& g) {
  const MuscleMesh m = build_muscle_mesh(g);
  const fe::GaussRule27& rule = fe::gauss_rule27();
  ZoneVolumes v;
  for (int e = 0; e < m.mesh.n_elements(); ++e) {
    const fe::Mat27x3 Xe = m.mesh.element_coordinates(e);
    const fe::ElementTissue& t = m.mesh.tissue[e];
    for (int q = 0; q < fe::n_gauss_points; ++q) {
      const double dV = (Xe.transpose() * rule.dN_dxi[q]).determinant() * rule.weight[q];
      v.total_mm3 += dV;
      if (t.gamma_ST[q] == 1) {
        v.fat_mm3 += dV;
        continue;
      }
      v.muscle_mm3 += t.gamma_M[q] * dV;
      if (t.gamma_M[q] == 0.99) v.aponeurosis_mm3 += dV;
    }
  }
  return v;
}

// Uniform cells along the body (no cells_along_zones).
MuscleGeometry with_cells(MuscleGeometry g, std::array<int, 3> cells, TissueZones zones) {
  g.cells = cells;
  g.tissue_zones = zones;
  g.cells_along_zones.clear();
  return g;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

TEST(MuscleMesh, GaussPointZonesStayPutUnderUniformRefinement) {
  const ModelConfig c = load_model_config(default_model_path()).config;
  for (const MuscleConfig* m : {&c.biceps, &c.triceps}) {
    MuscleGeometry g = m->geometry;
    ASSERT_EQ(g.cells, (std::array<int, 3>{3, 3, 16}));
    // Without tendons γ^M is 1 along the whole body, so the aponeurosis (γ^M = 0.99) is exactly
    // its band across and not also where a ramp happens to pass 0.99 between Gauss points.
    g.origin_tendon_fraction = g.insertion_tendon_fraction = g.transition_fraction = 0.0;
    const ZoneVolumes v1 = zone_volumes(with_cells(g, {3, 3, 16}, TissueZones::gauss_points));
    ASSERT_GT(v1.fat_mm3, 0.0);
    if (g.aponeurosis) {
      ASSERT_GT(v1.aponeurosis_mm3, 0.0);
    }
    for (const std::array<int, 3> cells : {std::array<int, 3>{6, 6, 32}, std::array<int, 3>{9, 9, 48}}) {
      const ZoneVolumes v = zone_volumes(with_cells(g, cells, TissueZones::gauss_points));
      SCOPED_TRACE(cells[0]);
      // What changes is only how well the Q2 mesh follows the swept surface: the 3-cell mesh
      // has 0.3 % (6 cells) and 0.4 % (9 cells) less volume; fat 0.03 %, aponeurosis 0.4–0.5 %.
      EXPECT_LT(rel(v.total_mm3, v1.total_mm3), 1e-2);
      EXPECT_LT(rel(v.fat_mm3, v1.fat_mm3), 1e-2);
      EXPECT_LT(rel(v.muscle_mm3, v1.muscle_mm3), 1e-2);
      if (g.aponeurosis) {
        EXPECT_LT(rel(v.aponeurosis_mm3, v1.aponeurosis_mm3), 1e-2);
      }
    }
    // Zones per element make the central column 1/3 of the width on 3 cells and 1/5 on 5:
    // the refined mesh is another body, which is what the per-point zones remove.
    const ZoneVolumes e3 = zone_volumes(with_cells(g, {3, 3, 16}, TissueZones::element_centres));
    const ZoneVolumes e5 = zone_volumes(with_cells(g, {5, 5, 32}, TissueZones::element_centres));
    EXPECT_GT(rel(e5.fat_mm3, e3.fat_mm3), 0.2);
  }
}

TEST(MuscleMesh, OnTheDefaultMeshBothZoneRulesPutFatAponeurosisAndPennationInTheSameElements) {
  const ModelConfig c = load_model_config(default_model_path()).config;
  for (const MuscleConfig* m : {&c.biceps, &c.triceps}) {
    MuscleGeometry g = m->geometry;
    g.pennation_deg = 15.0;  // docs/model.md §6's bipennate fibres, so that the sides are checked too
    // The shipped head splits end on an element face (4/16, 5/16), where both rules agree.
    const MuscleMesh a = build_muscle_mesh(with_cells(g, g.cells, TissueZones::gauss_points));
    const MuscleMesh b = build_muscle_mesh(with_cells(g, g.cells, TissueZones::element_centres));
    int n_fat = 0, n_apo = 0, n_pennate = 0;
    const fe::GaussRule27& rule = fe::gauss_rule27();
    for (int e = 0; e < a.mesh.n_elements(); ++e)
      for (int q = 0; q < fe::n_gauss_points; ++q) {
        const fe::Vec3 axial = (a.mesh.element_coordinates(e).transpose() * rule.dN_dxi[q]).col(2).normalized();
        const fe::ElementTissue &ta = a.mesh.tissue[e], &tb = b.mesh.tissue[e];
        ASSERT_EQ(ta.gamma_ST[q], tb.gamma_ST[q]) << "element " << e << " point " << q;
        n_fat += ta.gamma_ST[q];
        // Where γ^M is at least 0.99 both ways (the belly; the element rule samples the ramps
        // at the centre, the point rule at the point), the aponeurosis cap and the fibres agree.
        if (ta.gamma_ST[q] == 0 && ta.gamma_M[q] >= 0.99 && tb.gamma_M[q] >= 0.99) {
          ASSERT_EQ(ta.gamma_M[q] == 0.99, tb.gamma_M[q] == 0.99) << "element " << e << " point " << q;
          n_apo += ta.gamma_M[q] == 0.99;
          if (ta.gamma_M[q] == 1.0 && tb.gamma_M[q] == 1.0) {
            ASSERT_LT((ta.fibre[q] - tb.fibre[q]).norm(), 1e-12) << "element " << e << " point " << q;
            n_pennate += (ta.fibre[q] - axial).norm() > 0.1;  // 15° off the axis: |Δ| = 0.26
          }
        }
      }
    EXPECT_GT(n_fat, 0);
    if (g.aponeurosis) {
      EXPECT_GT(n_apo, 0);
    }
    EXPECT_GT(n_pennate, 0);
  }
}

namespace {

// The shipped geometry with every zone segment given its own elements along the body.
MuscleGeometry zone_aligned(MuscleGeometry g, std::array<int, 3> cells, std::vector<int> counts) {
  g.cells = cells;
  g.tissue_zones = TissueZones::gauss_points;
  g.cells_along_zones = std::move(counts);
  return g;
}

// The shipped counts, or the default ones used below when the shipped model has none.
std::vector<int> counts_of(const MuscleGeometry& g, std::vector<int> fallback) {
  return g.cells_along_zones.empty() ? fallback : g.cells_along_zones;
}

}  // namespace

TEST(MuscleMesh, GammaMFollowsTheSmoothRampAtEveryGaussPoint) {
  const ModelConfig c = load_model_config(default_model_path()).config;
  // Uniform cells along, and zone-aligned ones (where s(u) is piecewise linear).
  for (const bool aligned : {false, true}) {
    const MuscleGeometry g =
        aligned ? zone_aligned(c.biceps.geometry, {3, 3, 16}, counts_of(c.biceps.geometry, {1, 2, 2, 8, 2, 1}))
                : with_cells(c.biceps.geometry, {3, 3, 16}, TissueZones::gauss_points);
    const MuscleMesh m = build_muscle_mesh(g);
    const fe::GaussRule27& rule = fe::gauss_rule27();
    int n_ramp = 0;
    for (int e3 = 0; e3 < 16; ++e3)
      for (int q = 0; q < fe::n_gauss_points; ++q) {
        const double s = body_position_at(g, (e3 + 0.5 * (1 + rule.xi[q][2])) / 16);
        const fe::ElementTissue& t = m.mesh.tissue[m.mesh.element(0, 0, e3)];  // a corner column: no fat
        ASSERT_DOUBLE_EQ(t.gamma_M[q], muscle_fraction_at(g, s));
        n_ramp += t.gamma_M[q] > 0 && t.gamma_M[q] < 1;
      }
    EXPECT_GT(n_ramp, 0);  // the transition zones are resolved inside elements, not as steps
  }
}

TEST(MuscleMesh, ZoneAlignedCellsPutEveryZoneBoundaryOnAnElementFace) {
  const ModelConfig c = load_model_config(default_model_path()).config;
  const std::pair<const MuscleConfig*, std::vector<int>> muscles[] = {{&c.biceps, {1, 2, 2, 8, 2, 1}},
                                                                      {&c.triceps, {2, 2, 2, 6, 2, 2}}};
  for (const auto& [m, fallback] : muscles) {
    const MuscleGeometry g = zone_aligned(m->geometry, {3, 3, 16}, counts_of(m->geometry, fallback));
    const std::vector<double> s = zone_segments(g);
    ASSERT_EQ(s.size(), g.cells_along_zones.size() + 1);
    // The boundaries are the tendon ends, the transition ends and the fat's end, in order.
    EXPECT_DOUBLE_EQ(s[1], g.origin_tendon_fraction);
    EXPECT_DOUBLE_EQ(s[2], g.origin_tendon_fraction + g.transition_fraction);
    EXPECT_DOUBLE_EQ(s.end()[-2], 1.0 - g.insertion_tendon_fraction);
    EXPECT_NE(std::find(s.begin(), s.end(), g.head_split_fraction), s.end());
    const MuscleMesh mesh = build_muscle_mesh(g);
    int first = 0;
    for (std::size_t i = 0; i < g.cells_along_zones.size(); ++i) {
      // The face between segments lies where the zone changes, and the section's centre node
      // there sits on the centreline at that body position.
      EXPECT_NEAR(body_position_at(g, double(first) / g.cells[2]), s[i], 1e-12);
      const int centre = mesh.mesh.node(3, 3, 2 * first);
      EXPECT_LT((mesh.mesh.X[centre] - muscle_centreline(g, s[i])).norm(), 1e-9);
      // No element straddles a boundary: every Gauss point of the segment's elements is inside it.
      for (int e3 = first; e3 < first + g.cells_along_zones[i]; ++e3)
        for (const Vec3& xi : fe::gauss_rule27().xi) {
          const double sq = body_position_at(g, (e3 + 0.5 * (1 + xi[2])) / g.cells[2]);
          EXPECT_GT(sq, s[i]);
          EXPECT_LT(sq, s[i + 1]);
        }
      first += g.cells_along_zones[i];
    }
    // So the tendons are tendon at every point, and the belly next to the fat is muscle.
    const fe::ElementTissue& tendon = mesh.mesh.tissue[mesh.mesh.element(0, 0, 0)];
    const fe::ElementTissue& belly = mesh.mesh.tissue[mesh.mesh.element(0, 0, g.cells[2] / 2)];
    for (int q = 0; q < fe::n_gauss_points; ++q) {
      EXPECT_EQ(tendon.gamma_M[q], 0.0);
      EXPECT_EQ(belly.gamma_M[q], 1.0);
    }
  }
}

TEST(MuscleMesh, ZoneAlignedCellsRefineIntoTheSameBody) {
  const ModelConfig c = load_model_config(default_model_path()).config;
  const MuscleGeometry& shipped = c.biceps.geometry;
  std::vector<int> counts = counts_of(shipped, {1, 2, 2, 8, 2, 1});
  const MuscleGeometry coarse = zone_aligned(shipped, {3, 3, 16}, counts);
  for (int& n : counts) n *= 2;
  const MuscleGeometry fine = zone_aligned(shipped, {6, 6, 32}, counts);
  // Nested: every node of the coarse mesh is a node of the fine one.
  const MuscleMesh a = build_muscle_mesh(coarse), b = build_muscle_mesh(fine);
  for (int K = 0; K <= 32; ++K)
    for (int J = 0; J <= 6; ++J)
      for (int I = 0; I <= 6; ++I)
        EXPECT_LT((a.mesh.X[a.mesh.node(I, J, K)] - b.mesh.X[b.mesh.node(2 * I, 2 * J, 2 * K)]).norm(), 1e-9);
  // And the tissue stays where it was (to the Q2 mesh's geometric error, as for uniform cells).
  const ZoneVolumes v1 = zone_volumes(coarse), v2 = zone_volumes(fine);
  EXPECT_LT(rel(v2.total_mm3, v1.total_mm3), 5e-3);
  EXPECT_LT(rel(v2.muscle_mm3, v1.muscle_mm3), 5e-3);
  EXPECT_LT(rel(v2.fat_mm3, v1.fat_mm3), 5e-3);
}

TEST(MuscleMesh, ZoneCountsThatDoNotFitTheZonesAreAnInputError) {
  const ModelConfig c = load_model_config(default_model_path()).config;
  MuscleGeometry g = zone_aligned(c.biceps.geometry, {3, 3, 16}, {1, 2, 2, 8, 2, 1});
  EXPECT_EQ(cells_along_zones_error(g), "");
  g.cells_along_zones = {1, 2, 2, 8, 3};  // one count short
  EXPECT_THROW(build_muscle_mesh(g), InputError);
  g.cells_along_zones = {1, 2, 2, 8, 2, 2};  // sums to 17
  EXPECT_NE(cells_along_zones_error(g).find("sum to 17"), std::string::npos);
  // A geometry change that removes a zone (here the origin tendon, as a fit could) changes the count.
  g.cells_along_zones = {1, 2, 2, 8, 2, 1};
  g.origin_tendon_fraction = 0.0;
  EXPECT_NE(cells_along_zones_error(g).find("expected 5 counts"), std::string::npos);
}
