#include "equilibrium/bicubic.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "common/errors.hpp"

namespace elbow::eq {

std::vector<double> node_slopes(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  std::vector<double> d(n, 0.0);
  if (n < 2) return d;
  if (n == 2) {
    d[0] = d[1] = (y[1] - y[0]) / (x[1] - x[0]);
    return d;
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double hl = x[i] - x[i - 1], hr = x[i + 1] - x[i];
    const double sl = (y[i] - y[i - 1]) / hl, sr = (y[i + 1] - y[i]) / hr;
    d[i] = (hr * sl + hl * sr) / (hl + hr);  // derivative of the interpolating parabola at x[i]
  }
  {
    const double h0 = x[1] - x[0], h1 = x[2] - x[1];
    const double s0 = (y[1] - y[0]) / h0, s1 = (y[2] - y[1]) / h1;
    d[0] = s0 * (2 * h0 + h1) / (h0 + h1) - s1 * h0 / (h0 + h1);  // one-sided parabola at the start
  }
  {
    const double ha = x[n - 2] - x[n - 3], hb = x[n - 1] - x[n - 2];
    const double sa = (y[n - 2] - y[n - 3]) / ha, sb = (y[n - 1] - y[n - 2]) / hb;
    d[n - 1] = sb * (2 * hb + ha) / (ha + hb) - sa * hb / (ha + hb);  // one-sided parabola at the end
  }
  return d;
}

AxisLocator::AxisLocator(std::vector<double> nodes) : nodes_(std::move(nodes)) {
  const std::size_t n = nodes_.size();
  if (n < 2) throw InputError("interpolation axis needs at least 2 nodes");
  const double step = (nodes_.back() - nodes_.front()) / static_cast<double>(n - 1);
  uniform_ = true;
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(nodes_[i] - (nodes_.front() + step * static_cast<double>(i))) > 1e-12 * (1.0 + std::abs(step)))
      uniform_ = false;
  inv_step_ = 1.0 / step;
  if (uniform_) return;
  // Four buckets per cell on average: the walk from a bucket's cell is short.
  const std::size_t buckets = 4 * n;
  inv_bucket_ = static_cast<double>(buckets) / (nodes_.back() - nodes_.front());
  bucket_cell_.resize(buckets + 1);
  for (std::size_t b = 0; b <= buckets; ++b)
    bucket_cell_[b] = binary_search_cell(nodes_.front() + static_cast<double>(b) / inv_bucket_);
}

int AxisLocator::binary_search_cell(double x) const {
  const int last = static_cast<int>(nodes_.size()) - 2;
  const int i = static_cast<int>(std::upper_bound(nodes_.begin(), nodes_.end(), x) - nodes_.begin()) - 1;
  return std::clamp(i, 0, last);
}

int AxisLocator::bucket_cell(double x) const {
  const int last = static_cast<int>(nodes_.size()) - 2;
  if (!(x > nodes_.front() && x < nodes_.back())) return binary_search_cell(x);  // the ends, and NaN
  const auto b = static_cast<std::size_t>((x - nodes_.front()) * inv_bucket_);
  int i = bucket_cell_[std::min(b, bucket_cell_.size() - 1)];
  // The bucket's start was rounded: step back or on until nodes[i] <= x < nodes[i + 1].
  while (i > 0 && x < nodes_[static_cast<std::size_t>(i)]) --i;
  while (i < last && x >= nodes_[static_cast<std::size_t>(i + 1)]) ++i;
  return i;
}

BicubicSurface::BicubicSurface(const std::vector<double>& theta_deg, const std::vector<double>& alpha,
                               const RowMatrixXd& values, const RowMatrixXu8& converged)
    : theta_(theta_deg), alpha_(alpha) {
  const int nt = static_cast<int>(theta_deg.size()), na = static_cast<int>(alpha.size());
  if (values.rows() != nt || values.cols() != na || converged.rows() != nt || converged.cols() != na)
    throw InputError("force surface shape does not match its axes");
  n_alpha_cells_ = na - 1;

  // Node slopes: ∂/∂θ along each α column, ∂/∂α along each θ row, cross slope from the θ slopes.
  RowMatrixXd f_t(nt, na), f_a(nt, na), f_ta(nt, na);
  for (int j = 0; j < na; ++j) {
    std::vector<double> col(static_cast<std::size_t>(nt));
    for (int i = 0; i < nt; ++i) col[static_cast<std::size_t>(i)] = values(i, j);
    const auto d = node_slopes(theta_deg, col);
    for (int i = 0; i < nt; ++i) f_t(i, j) = d[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < nt; ++i) {
    std::vector<double> row(values.row(i).data(), values.row(i).data() + na);
    std::vector<double> row_t(f_t.row(i).data(), f_t.row(i).data() + na);
    const auto d = node_slopes(alpha, row);
    const auto dd = node_slopes(alpha, row_t);
    for (int j = 0; j < na; ++j) {
      f_a(i, j) = d[static_cast<std::size_t>(j)];
      f_ta(i, j) = dd[static_cast<std::size_t>(j)];
    }
  }

  // Cubic Hermite in monomial form: [c0 c1 c2 c3] = H [p0 p1 m0 m1].
  Eigen::Matrix4d H;
  H << 1, 0, 0, 0, 0, 0, 1, 0, -3, 3, -2, -1, 2, -2, 1, 1;
  cells_.resize(static_cast<std::size_t>(nt - 1) * static_cast<std::size_t>(na - 1));
  for (int i = 0; i + 1 < nt; ++i) {
    const double ht = theta_deg[static_cast<std::size_t>(i + 1)] - theta_deg[static_cast<std::size_t>(i)];
    for (int j = 0; j + 1 < na; ++j) {
      const double ha = alpha[static_cast<std::size_t>(j + 1)] - alpha[static_cast<std::size_t>(j)];
      Eigen::Matrix4d F;
      F << values(i, j), values(i, j + 1), ha * f_a(i, j), ha * f_a(i, j + 1),                 //
          values(i + 1, j), values(i + 1, j + 1), ha * f_a(i + 1, j), ha * f_a(i + 1, j + 1),  //
          ht * f_t(i, j), ht * f_t(i, j + 1), ht * ha * f_ta(i, j), ht * ha * f_ta(i, j + 1),  //
          ht * f_t(i + 1, j), ht * f_t(i + 1, j + 1), ht * ha * f_ta(i + 1, j), ht * ha * f_ta(i + 1, j + 1);
      const Eigen::Matrix4d A = H * F * H.transpose();
      Cell& cell = cells_[cell_index(i, j)];
      auto& c = cell.a;
      for (int p = 0; p < 4; ++p)
        for (int q = 0; q < 4; ++q) c[static_cast<std::size_t>(4 * p + q)] = A(p, q);
      // Corner values from the monomial coefficients, summed in the order evaluate() once did.
      cell.f01 = c[0] + c[1] + c[2] + c[3];
      cell.f10 = 0;
      cell.f11 = 0;
      for (int p = 0; p < 4; ++p) {
        cell.f10 += c[static_cast<std::size_t>(4 * p)];
        for (int q = 0; q < 4; ++q) cell.f11 += c[static_cast<std::size_t>(4 * p + q)];
      }

      // The patch depends on nodes i-1..i+2 and j-1..j+2 through the slopes.
      bool ok = true;
      for (int ii = std::max(i - 1, 0); ii <= std::min(i + 2, nt - 1); ++ii)
        for (int jj = std::max(j - 1, 0); jj <= std::min(j + 2, na - 1); ++jj) ok = ok && converged(ii, jj) == 1;
      cell.trusted = ok ? 1 : 0;
    }
  }
}

SurfaceSample BicubicSurface::evaluate(const AxisPoint& theta, double alpha) const {
  const AxisPoint al = alpha_.locate(alpha);
  const int i = theta.cell, j = al.cell;
  const double ht = theta.width, ha = al.width;
  const double u = theta.offset, v = al.offset;
  const bool inside = theta.inside && al.inside;
  const Cell& cell = cells_[cell_index(i, j)];
  const auto& c = cell.a;

  // Horner in v for each power of u, then in u; derivatives alongside.
  double r[4], rv[4];
  for (int p = 0; p < 4; ++p) {
    const double* cp = &c[static_cast<std::size_t>(4 * p)];
    r[p] = ((cp[3] * v + cp[2]) * v + cp[1]) * v + cp[0];
    rv[p] = (3 * cp[3] * v + 2 * cp[2]) * v + cp[1];
  }
  SurfaceSample s;
  s.value = ((r[3] * u + r[2]) * u + r[1]) * u + r[0];
  s.d_dtheta_per_deg = ((3 * r[3] * u + 2 * r[2]) * u + r[1]) / ht;
  s.d_dalpha = (((rv[3] * u + rv[2]) * u + rv[1]) * u + rv[0]) / ha;

  const double bilinear = (1 - u) * ((1 - v) * c[0] + v * cell.f01) + u * ((1 - v) * cell.f10 + v * cell.f11);
  s.error_estimate = std::abs(s.value - bilinear);
  s.trusted = inside && cell.trusted != 0;
  return s;
}

}  // namespace elbow::eq
