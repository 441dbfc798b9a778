#pragma once
// C¹ piecewise-bicubic Hermite surface on a rectilinear, possibly non-uniform (θ, α) grid,
// with analytic ∂/∂θ, ∂/∂α, a per-query error estimate and a per-cell trust flag.
//
// Node slopes are the derivative of the parabola through three neighbouring nodes (second
// order on non-uniform spacing, one-sided at the ends); the cross slope is the same operator
// applied to the θ slopes along α. The cell patch is the tensor Hermite interpolant of those
// values, so value and first derivatives are continuous across cell edges, and the surface
// reproduces every node exactly. Coefficients are precomputed per cell for fast queries.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "equilibrium/table_file.hpp"

namespace elbow::eq {

// Three-point (parabola) node slopes of samples y on a strictly increasing axis x.
std::vector<double> node_slopes(const std::vector<double>& x, const std::vector<double>& y);

// Where a coordinate falls on an axis: its cell, the coordinate clamped to the axis, and its
// offset in the cell as a fraction of the cell's width.
struct AxisPoint {
  int cell = 0;
  double x = 0.0;       // clamped to [front, back]
  double offset = 0.0;  // (x − nodes[cell]) / width
  double width = 1.0;   // nodes[cell + 1] − nodes[cell]
  bool inside = false;  // the coordinate itself lay in [front, back]
};

// Locates x on a strictly increasing axis: the cell index (clamped to [0, n-2]), the same as
// a binary search. A non-uniform axis is found through equal buckets, each knowing the cell
// of its start, and a short walk: a solve's probes land anywhere, and the branches of a
// binary search mispredict.
class AxisLocator {
 public:
  AxisLocator() = default;
  explicit AxisLocator(std::vector<double> nodes);
  // Inline: every surface evaluation locates two coordinates, and the uniform case is a
  // multiply and a floor.
  int cell(double x) const {
    if (!uniform_) return bucket_cell(x);
    const int last = static_cast<int>(nodes_.size()) - 2;
    // Clamped as a double: the cast of NaN or of a value beyond int is undefined.
    const double f = std::floor((x - nodes_.front()) * inv_step_);
    int i = f >= 0.0 ? (f < last ? static_cast<int>(f) : last) : 0;
    // The product rounds, and the nodes are uniform only to 1e-12: within an ulp of a node
    // the floor can be one cell off. One step puts it where the binary search would.
    if (i > 0 && x < nodes_[static_cast<std::size_t>(i)])
      --i;
    else if (i < last && x >= nodes_[static_cast<std::size_t>(i + 1)])
      ++i;
    return i;
  }
  AxisPoint locate(double x) const {
    AxisPoint p;
    p.inside = x >= nodes_.front() && x <= nodes_.back();
    p.x = std::clamp(x, nodes_.front(), nodes_.back());
    p.cell = cell(p.x);
    const auto i = static_cast<std::size_t>(p.cell);
    p.width = nodes_[i + 1] - nodes_[i];
    p.offset = (p.x - nodes_[i]) / p.width;
    return p;
  }
  const std::vector<double>& nodes() const { return nodes_; }
  double front() const { return nodes_.front(); }
  double back() const { return nodes_.back(); }

 private:
  int binary_search_cell(double x) const;
  int bucket_cell(double x) const;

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
  SurfaceSample evaluate(double theta_deg, double alpha) const { return evaluate(locate_theta(theta_deg), alpha); }
  // The same, at a θ already located: surfaces on one θ axis (a table's muscles) share the
  // location of a probe's θ. theta must come from locate_theta of a surface with the same θ nodes.
  SurfaceSample evaluate(const AxisPoint& theta, double alpha) const;
  AxisPoint locate_theta(double theta_deg) const { return theta_.locate(theta_deg); }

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
