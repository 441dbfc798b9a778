#include "fe_core/assembly.hpp"

#include <algorithm>
#include <memory>

namespace elbow::fe {

DofMap::DofMap(const Mesh& mesh, const std::vector<bool>& constrained) {
  n_u_dofs_ = 3 * mesh.n_nodes();
  const int n = n_u_dofs_ + mesh.n_pressure_nodes;
  free_index_.assign(n, -1);
  for (int i = 0; i < n; ++i)
    if (!(i < int(constrained.size()) && constrained[i])) free_index_[i] = n_free_++;
}

Eigen::VectorXd DofMap::free_part(const Eigen::VectorXd& full, double sign) const {
  Eigen::VectorXd out(n_free_);
  for (int i = 0; i < n_dofs(); ++i)
    if (const int f = free_index_[std::size_t(i)]; f >= 0) out[f] = sign * full[i];
  return out;
}

void DofMap::add_free(Eigen::VectorXd& full, const Eigen::VectorXd& free, double scale) const {
  for (int i = 0; i < n_dofs(); ++i)
    if (const int f = free_index_[std::size_t(i)]; f >= 0) full[i] += scale * free[f];
}

std::array<int, n_element_dofs> DofMap::element_dofs(const Mesh& mesh, int e) const {
  std::array<int, n_element_dofs> d;
  for (int a = 0; a < n_hex27_nodes; ++a)
    for (int k = 0; k < 3; ++k) d[3 * a + k] = 3 * mesh.elements[e][a] + k;
  for (int c = 0; c < n_hex8_nodes; ++c) d[n_element_u_dofs + c] = n_u_dofs_ + mesh.pressure_elements[e][c];
  return d;
}

Assembler::Assembler(const Mesh& mesh, const DofMap& dofs) : mesh_(mesh), dofs_(dofs) {
  const int n_el = mesh.n_elements();
  element_dofs_.resize(n_el);
  std::vector<Eigen::Triplet<double, int>> entries;
  entries.reserve(std::size_t(n_el) * n_element_dofs * n_element_dofs / 2);
  for (int e = 0; e < n_el; ++e) {
    element_dofs_[e] = dofs.element_dofs(mesh, e);
    for (int i = 0; i < n_element_dofs; ++i) {
      const int fi = dofs.free_index(element_dofs_[e][i]);
      if (fi < 0) continue;
      for (int j = 0; j < n_element_dofs; ++j) {
        const int fj = dofs.free_index(element_dofs_[e][j]);
        if (fj >= 0) entries.emplace_back(fi, fj, 0.0);
      }
    }
  }
  K_.resize(dofs.n_free(), dofs.n_free());
  K_.setFromTriplets(entries.begin(), entries.end());
  K_.makeCompressed();
  // Map each element entry to its slot in the compressed value array once, so assembly
  // is a plain indexed add with no searches or allocations.
  value_index_.resize(n_el);
  const int* outer = K_.outerIndexPtr();
  const int* inner = K_.innerIndexPtr();
  for (int e = 0; e < n_el; ++e) {
    auto& map = value_index_[e];
    for (int j = 0; j < n_element_dofs; ++j) {
      const int fj = dofs.free_index(element_dofs_[e][j]);
      for (int i = 0; i < n_element_dofs; ++i) {
        const int fi = dofs.free_index(element_dofs_[e][i]);
        int slot = -1;
        if (fi >= 0 && fj >= 0) slot = int(std::lower_bound(inner + outer[fj], inner + outer[fj + 1], fi) - inner);
        map[i + n_element_dofs * j] = slot;
      }
    }
  }
}

AssemblyStatus Assembler::assemble(const MuscleLaw& law, const Eigen::VectorXd& U, Eigen::VectorXd& R, bool want_K,
                                   const Eigen::VectorXd* dU_constrained, Eigen::VectorXd* coupling) {
  AssemblyStatus status;
  status.min_J = std::numeric_limits<double>::infinity();
  R.setZero(dofs_.n_dofs());
  const bool want_coupling = dU_constrained && coupling;
  if (want_coupling) coupling->setZero(dofs_.n_free());
  if (want_K) std::fill(K_.valuePtr(), K_.valuePtr() + K_.nonZeros(), 0.0);
  double* values = K_.valuePtr();

  // Element scratch lives on the heap once per call (ElementMatrix is 62 KiB).
  auto Ke = std::make_unique<ElementMatrix>();
  ElementVector Re;
  Mat27x3 Xe, xe;
  Vec8 pe;
  for (int e = 0; e < mesh_.n_elements(); ++e) {
    const auto& d = element_dofs_[e];
    for (int a = 0; a < n_hex27_nodes; ++a) {
      const Vec3& Xa = mesh_.X[mesh_.elements[e][a]];
      Xe.row(a) = Xa.transpose();
      for (int k = 0; k < 3; ++k) xe(a, k) = Xa[k] + U[d[3 * a + k]];
    }
    for (int c = 0; c < n_hex8_nodes; ++c) pe[c] = U[d[n_element_u_dofs + c]];
    const bool need_K = want_K || want_coupling;
    const ElementKinematics kin = mixed_element(law, mesh_.tissue[e], Xe, xe, pe, Re, need_K ? Ke.get() : nullptr);
    status.min_J = std::min(status.min_J, kin.min_J);
    if (!kin.valid) {
      status.valid = false;
      continue;
    }
    for (int i = 0; i < n_element_dofs; ++i) R[d[i]] += Re[i];
    if (want_K) {
      const auto& map = value_index_[e];
      for (int j = 0; j < n_element_dofs; ++j)
        for (int i = 0; i < n_element_dofs; ++i) {
          const int slot = map[i + n_element_dofs * j];
          if (slot >= 0) values[slot] += (*Ke)(i, j);
        }
    }
    if (want_coupling) {
      ElementVector dUe;
      bool any = false;
      for (int j = 0; j < n_element_dofs; ++j) {
        dUe[j] = dofs_.free_index(d[j]) < 0 ? (*dU_constrained)[d[j]] : 0.0;
        any = any || dUe[j] != 0.0;
      }
      if (!any) continue;
      const ElementVector f = (*Ke) * dUe;
      for (int i = 0; i < n_element_dofs; ++i) {
        const int fi = dofs_.free_index(d[i]);
        if (fi >= 0) (*coupling)[fi] += f[i];
      }
    }
  }
  if (contact_) assemble_contact(U, R, want_K, dU_constrained, coupling, status);
  return status;
}

void Assembler::gather_face(const BoundaryFace& face, const Eigen::VectorXd& U, FaceCoordinates& X,
                            FaceCoordinates& x) const {
  const auto& d = element_dofs_[face.element];
  for (int a = 0; a < n_face_nodes; ++a) {
    const int la = face.local_nodes[a];
    const Vec3& Xa = mesh_.X[mesh_.elements[face.element][la]];
    X.row(a) = Xa.transpose();
    for (int k = 0; k < 3; ++k) x(a, k) = Xa[k] + U[d[3 * la + k]];
  }
}

void Assembler::assemble_contact(const Eigen::VectorXd& U, Eigen::VectorXd& R, bool want_K,
                                 const Eigen::VectorXd* dU_constrained, Eigen::VectorXd* coupling,
                                 AssemblyStatus& status) {
  const bool want_coupling = dU_constrained && coupling;
  const bool need_K = want_K || want_coupling;
  double* values = K_.valuePtr();
  FaceCoordinates Xf, xf;
  FaceVector Rf;
  FaceMatrix Kf;
  for (const BoundaryFace& face : contact_->faces) {
    gather_face(face, U, Xf, xf);
    const FaceContactResult r =
        contact_face(*contact_->bone, contact_->law, Xf, xf, Rf, need_K ? &Kf : nullptr);
    status.contact.add(r);
    if (r.n_active == 0) continue;
    const auto& d = element_dofs_[face.element];
    // Face DoF 3a + k is element DoF 3 local_nodes[a] + k: reuse the element's slots.
    std::array<int, n_face_dofs> local;
    for (int a = 0; a < n_face_nodes; ++a)
      for (int k = 0; k < 3; ++k) local[3 * a + k] = 3 * face.local_nodes[a] + k;
    for (int i = 0; i < n_face_dofs; ++i) R[d[local[i]]] += Rf[i];
    if (want_K) {
      const auto& map = value_index_[face.element];
      for (int j = 0; j < n_face_dofs; ++j)
        for (int i = 0; i < n_face_dofs; ++i) {
          const int slot = map[local[i] + n_element_dofs * local[j]];
          if (slot >= 0) values[slot] += Kf(i, j);
        }
    }
    if (want_coupling) {
      FaceVector dUf;
      for (int j = 0; j < n_face_dofs; ++j) {
        const int dof = d[local[j]];
        dUf[j] = dofs_.free_index(dof) < 0 ? (*dU_constrained)[dof] : 0.0;
      }
      if (dUf.isZero(0.0)) continue;
      const FaceVector f = Kf * dUf;
      for (int i = 0; i < n_face_dofs; ++i) {
        const int fi = dofs_.free_index(d[local[i]]);
        if (fi >= 0) (*coupling)[fi] += f[i];
      }
    }
  }
}

ContactTotals Assembler::contact_state(const Eigen::VectorXd& U, std::vector<FaceContactResult>* faces) const {
  ContactTotals totals;
  if (faces) faces->clear();
  if (!contact_) return totals;
  FaceCoordinates Xf, xf;
  FaceVector Rf;
  for (const BoundaryFace& face : contact_->faces) {
    gather_face(face, U, Xf, xf);
    const FaceContactResult r = contact_face(*contact_->bone, contact_->law, Xf, xf, Rf, nullptr);
    totals.add(r);
    if (faces) faces->push_back(r);
  }
  return totals;
}

}  // namespace elbow::fe
