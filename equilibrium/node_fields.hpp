#pragma once
// The per-(θ, α)-node outputs of a tabulation (docs/model.md §9), declared once. kNodeFields and
// kFibreFields drive the table file's reader, writer and validator, the tabulator's column
// checkpoint/MPI codec, the tabulator's copy of nodes into a MuscleTable and the service's
// optional-field list; adding a field is one member in MuscleTable, one in NodeValues (or
// NodeFibres) and one entry here.
#include <array>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "equilibrium/table_file.hpp"

namespace elbow::eq {

// One node's scalar outputs; each member is named like its dataset. Force-like values are NaN
// where their solve failed (converged = 0), so a failed node can never pass for data.
struct NodeValues {
  std::uint8_t converged = 0;
  std::int32_t newton_iterations = 0;
  double force_N = 0.0, hinge_moment_Nmm = 0.0, residual_norm = 0.0;
  double contact_force_N = 0.0, contact_normal_integral_N = 0.0;
  std::array<double, 3> reaction_N{};
  // The companion solve without contact (paper Fig. 10), when the job asks for it.
  std::uint8_t converged_no_contact = 0;
  double force_no_contact_N = 0.0;
};

// One node's fibre stretch at every Gauss point, [n_elements × 27], or empty without fields.
struct NodeFibres {
  std::vector<float> fibre_stretch;
  std::vector<float> fibre_stretch_no_contact;
};

enum class ElementType { float64, uint8, int32 };
enum class Presence { required, optional };
// The contact solve, or the no-contact companion run on the same grid.
enum class Solve { contact, no_contact };
// converged: the solve's 0/1 flag. force: a magnitude, finite and >= 0 wherever its solve's flag
// is 1 (docs/model.md §9). value: anything, NaN included.
enum class Role { converged, force, value };

// One per-node dataset: [n_theta, n_alpha] in the file when width is 1, else
// [n_theta, n_alpha, width]; in MuscleTable a row-major matrix holding node n = i · n_alpha + j
// at data()[n · width + k] either way.
template <typename TableMember, typename ValueMember>
struct NodeField {
  using Table = TableMember;  // RowMatrixXd, RowMatrixXu8 or RowMatrixXi32
  using Value = ValueMember;  // its Scalar, or an array of width of them
  const char* name;
  ElementType type;
  int width;
  Presence presence;
  Solve solve;
  Role role;
  TableMember MuscleTable::*table;
  ValueMember NodeValues::*value;
};

// Ordered as the column codec writes a point (tabulate/column_record.cpp): changing the order
// changes the checkpoint bytes.
inline constexpr std::tuple kNodeFields{
    NodeField{"converged", ElementType::uint8, 1, Presence::required, Solve::contact, Role::converged,
              &MuscleTable::converged, &NodeValues::converged},
    NodeField{"newton_iterations", ElementType::int32, 1, Presence::optional, Solve::contact, Role::value,
              &MuscleTable::newton_iterations, &NodeValues::newton_iterations},
    NodeField{"force_N", ElementType::float64, 1, Presence::required, Solve::contact, Role::force,
              &MuscleTable::force_N, &NodeValues::force_N},
    NodeField{"hinge_moment_Nmm", ElementType::float64, 1, Presence::optional, Solve::contact, Role::value,
              &MuscleTable::hinge_moment_Nmm, &NodeValues::hinge_moment_Nmm},
    NodeField{"residual_norm", ElementType::float64, 1, Presence::optional, Solve::contact, Role::value,
              &MuscleTable::residual_norm, &NodeValues::residual_norm},
    NodeField{"contact_force_N", ElementType::float64, 1, Presence::optional, Solve::contact, Role::value,
              &MuscleTable::contact_force_N, &NodeValues::contact_force_N},
    NodeField{"contact_normal_integral_N", ElementType::float64, 1, Presence::optional, Solve::contact, Role::value,
              &MuscleTable::contact_normal_integral_N, &NodeValues::contact_normal_integral_N},
    NodeField{"reaction_N", ElementType::float64, 3, Presence::optional, Solve::contact, Role::value,
              &MuscleTable::reaction_N, &NodeValues::reaction_N},
    NodeField{"converged_no_contact", ElementType::uint8, 1, Presence::optional, Solve::no_contact, Role::converged,
              &MuscleTable::converged_no_contact, &NodeValues::converged_no_contact},
    NodeField{"force_no_contact_N", ElementType::float64, 1, Presence::optional, Solve::no_contact, Role::force,
              &MuscleTable::force_no_contact_N, &NodeValues::force_no_contact_N},
};

// [n_theta, n_alpha, n_elements, 27] float32, always optional; one per solve.
struct FibreField {
  const char* name;
  Solve solve;
  std::vector<float> MuscleTable::*table;
  std::vector<float> NodeFibres::*value;
};
inline constexpr FibreField kFibreFields[] = {
    {"fibre_stretch", Solve::contact, &MuscleTable::fibre_stretch, &NodeFibres::fibre_stretch},
    {"fibre_stretch_no_contact", Solve::no_contact, &MuscleTable::fibre_stretch_no_contact,
     &NodeFibres::fibre_stretch_no_contact},
};

template <typename F>
constexpr void for_each_node_field(F&& f) {
  std::apply([&](const auto&... field) { (f(field), ...); }, kNodeFields);
}

// A value member's k-th component: the value itself for width 1, an element of an array otherwise.
template <typename T>
constexpr auto& component(T& v, [[maybe_unused]] std::size_t k) {
  if constexpr (std::is_arithmetic_v<std::remove_const_t<T>>)
    return v;
  else
    return v[k];
}

// Node n's component k of a field's table matrix (layout above).
template <typename Field>
auto& table_entry(const Field& field, MuscleTable& m, std::size_t n, std::size_t k) {
  return (m.*field.table).data()[n * std::size_t(field.width) + k];
}
template <typename Field>
const auto& table_entry(const Field& field, const MuscleTable& m, std::size_t n, std::size_t k) {
  return (m.*field.table).data()[n * std::size_t(field.width) + k];
}

namespace node_fields_detail {
template <typename Scalar>
constexpr ElementType element_type_of() {
  if constexpr (std::is_same_v<Scalar, double>) return ElementType::float64;
  else if constexpr (std::is_same_v<Scalar, std::uint8_t>) return ElementType::uint8;
  else return ElementType::int32;
}

// The declaration agrees with the members it names: element type and width match both member
// types, flags are uint8 and required fields are width-1 fields of the contact solve.
template <typename Field>
constexpr bool consistent(const Field& f) {
  using Value = typename Field::Value;
  using Scalar = std::remove_reference_t<decltype(component(std::declval<Value&>(), 0))>;
  using Table = typename Field::Table;
  const int width = std::is_arithmetic_v<Value> ? 1 : int(sizeof(Value) / sizeof(Scalar));
  return f.type == element_type_of<Scalar>() && std::is_same_v<typename Table::Scalar, Scalar> &&
         f.width == width && (f.role != Role::converged || f.type == ElementType::uint8) &&
         (f.presence == Presence::optional || (f.solve == Solve::contact && f.width == 1));
}
}  // namespace node_fields_detail

static_assert(std::apply([](const auto&... f) { return (node_fields_detail::consistent(f) && ...); }, kNodeFields),
              "kNodeFields disagrees with the members it names");

}  // namespace elbow::eq
