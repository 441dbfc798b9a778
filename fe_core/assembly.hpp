#pragma once
// Global DoF numbering and assembly of the mixed u–p system into a sparse matrix with a
// fixed pattern. Assembly sees element and contact-face vectors/matrices and DoF numbers
// only, never a material's or a contact law's formulas.
//
// Global layout: displacement of node n, component d at 3n + d; pressure node q at
// 3 n_nodes + q. Constrained (Dirichlet) DoFs are removed from the linear system; the
// residual is still assembled for them: there it is the reaction force.
#include <array>
#include <vector>

#include <Eigen/Dense>

#include "fe_core/contact.hpp"
#include "fe_core/mesh.hpp"
#include "fe_core/mixed_element.hpp"
#include "fe_core/sparse_solver.hpp"

namespace elbow::fe {

class DofMap {
 public:
  // constrained[i] true for each constrained global DoF (size n_dofs()).
  DofMap(const Mesh& mesh, const std::vector<bool>& constrained);
  int n_dofs() const { return int(free_index_.size()); }
  int n_free() const { return n_free_; }
  int n_u_dofs() const { return n_u_dofs_; }
  int free_index(int dof) const { return free_index_[dof]; }  // −1 if constrained
  // The free entries of a full vector (size n_dofs()), in free order, each times sign.
  Eigen::VectorXd free_part(const Eigen::VectorXd& full, double sign = 1.0) const;
  // full[i] += scale · free[free_index(i)] at every free DoF i.
  void add_free(Eigen::VectorXd& full, const Eigen::VectorXd& free, double scale = 1.0) const;
  std::array<int, n_element_dofs> element_dofs(const Mesh& mesh, int e) const;

 private:
  std::vector<int> free_index_;
  int n_free_ = 0, n_u_dofs_ = 0;
};

struct AssemblyStatus {
  bool valid = true;   // every Gauss point has J > 0
  double min_J = 0.0;
  ContactTotals contact;  // zero without an active contact set
};

class Assembler {
 public:
  Assembler(const Mesh& mesh, const DofMap& dofs);

  // The free–free tangent with its final pattern (values zero): analyse once.
  const SparseMatrix& matrix() const { return K_; }

  // At state U (all DoFs: displacements then pressures): R = full residual (size n_dofs),
  // K (if requested) = free–free tangent in matrix(). If dU_constrained is given (zero on
  // free DoFs), also forms coupling = K_fc dU_c on the free DoFs (the predictor's load).
  AssemblyStatus assemble(const MuscleLaw& law, const Eigen::VectorXd& U, Eigen::VectorXd& R, bool want_K,
                          const Eigen::VectorXd* dU_constrained = nullptr, Eigen::VectorXd* coupling = nullptr);

  int n_nonzeros() const { return int(K_.nonZeros()); }

  // Contact faces assembled with the elements from now on; nullptr switches contact off.
  // Not owned. A face's DoFs are its element's, so the matrix pattern does not change.
  void set_contact(const ContactSet* contact) { contact_ = contact; }
  const ContactSet* contact() const { return contact_; }
  // Evaluates the contact set at state U without assembling; per-face results if asked.
  ContactTotals contact_state(const Eigen::VectorXd& U, std::vector<FaceContactResult>* faces = nullptr) const;

 private:
  void gather_face(const BoundaryFace& face, const Eigen::VectorXd& U, FaceCoordinates& X, FaceCoordinates& x) const;
  void assemble_contact(const Eigen::VectorXd& U, Eigen::VectorXd& R, bool want_K,
                        const Eigen::VectorXd* dU_constrained, Eigen::VectorXd* coupling, AssemblyStatus& status);

  const Mesh& mesh_;
  const DofMap& dofs_;
  SparseMatrix K_;
  std::vector<std::array<int, n_element_dofs>> element_dofs_;
  // Position in K_'s value array of local entry (i, j) of element e, or −1.
  std::vector<std::array<int, n_element_dofs * n_element_dofs>> value_index_;
  const ContactSet* contact_ = nullptr;
};

}  // namespace elbow::fe
