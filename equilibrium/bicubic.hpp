#pragma once
// C¹ piecewise-bicubic Hermite surface on a rectilinear, possibly non-uniform (θ, α) grid,
// with analytic ∂/∂θ, ∂/∂α, a per-query error estimate and a per-cell trust flag.
//
// Node slopes are the derivative of the parabola through three neighbouring nodes (second
// order on non-uniform spacing, one-sided at the ends); the cross slope is the same operator
// applied to the θ slopes along α. The cell patch is the tensor Hermite interpolant of those
// values, so value and first derivatives are continuous across cell edges, and the surface
// reproduces every node exactly. Coefficients are precomputed per cell for fast queries.
#include <array>
#include <cstdint>
#include <vector>

#include "equilibrium/table_file.hpp"

namespace elbow::eq {

// Three-point (parabola) node slopes of samples y on a strictly increasing axis x.
std::vector<double> node_slopes(const std::vector<double>& x, const std::vector<double>& y);

// Locates x on a strictly increasing axis: the cell index (clamped to [0, n-2]), the same as
// a binary search. A non-uniform axis is found through equal buckets, each knowing the cell
// of its start, and a short walk: a solve's probes land anywhere, and the branches of a
// binary search mispredict.
class AxisLocator {
 public:
  AxisLocator() = default;
  explicit AxisLocator(std::vector<double> nodes);
  int cell(double x) const;
  const std::vector<double>& nodes() const { return nodes_; }
  double front() const { return nodes_.front(); }
  double back() const { return nodes_.back(); }

 private:
  int binary_search_cell(double x) const;

  std::vector<double> nodes_;
  bool uniform_ = false;
  double inv_step_ = 0.0;
  std::vector<int> bucket_cell_;  // non-uniform axes: the cell of each bucket's start
  double inv_bucket_ = 0.0;
};

struct SurfaceSample {
  double value = 0.0;
  double d_dtheta_per_deg = 0.0;
  double d_dalpha = 0.0;
  double error_estimate = 0.0;  // |bicubic − bilinear| at the query, same unit as value
  bool trusted = false;         // inside the grid and every stencil node converged
};

class BicubicSurface {
 public:
  BicubicSurface() = default;
  BicubicSurface(const std::vector<double>& theta_deg, const std::vector<double>& alpha, const RowMatrixXd& values,
                 const RowMatrixXu8& converged);

  // Queries outside the grid are evaluated at the nearest grid point and marked untrusted.
  SurfaceSample evaluate(double theta_deg, double alpha) const;

  const std::vector<double>& theta_nodes() const { return theta_.nodes(); }
  const std::vector<double>& alpha_nodes() const { return alpha_.nodes(); }
  bool cell_trusted(int i_theta, int j_alpha) const { return cells_[cell_index(i_theta, j_alpha)].trusted != 0; }

 private:
  std::size_t cell_index(int i, int j) const {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(n_alpha_cells_) + static_cast<std::size_t>(j);
  }

  // One cell's patch, with what every query of it needs in the same few cache lines.
  struct Cell {
    std::array<double, 16> a;  // a[4*p + q] multiplies u^p v^q
    double f01, f10, f11;      // the patch at its corners (f00 = a[0]), for the bilinear error estimate
    std::uint8_t trusted;
  };
  AxisLocator theta_;
  AxisLocator alpha_;
  int n_alpha_cells_ = 0;
  std::vector<Cell> cells_;
};

}  // namespace elbow::eq
