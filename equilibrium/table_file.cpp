// HDF5 side of the force table (docs/model.md §9). The only translation unit that includes hdf5.h.
#include "equilibrium/table_file.hpp"

#include <hdf5.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <utility>

#include "equilibrium/isolated_call.hpp"
#include "equilibrium/node_fields.hpp"
#include "equilibrium/output_file.hpp"
#include "common/errors.hpp"

namespace elbow::eq {
namespace {

// Owns one HDF5 identifier; the closer depends on the kind of object.
class Handle {
 public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), closer_(other.closer_) {}
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

// HDF5 prints its error stack by default; our messages are one line, so silence it.
void silence_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

[[noreturn]] void fail(const std::string& label, const std::string& problem) {
  throw InputError(label + ": " + problem);
}

// Node datasets with Presence::required come first wherever a muscle group is read, written or
// checked, so a table that lacks force_N is told so before anything about its optional datasets.
template <typename Visit>
void for_each_node_field_required_first(Visit&& visit) {
  for (Presence presence : {Presence::required, Presence::optional})
    for_each_node_field([&](const auto& f) {
      if (f.presence == presence) visit(f);
    });
}

template <typename Field>
using ScalarOf = typename Field::Table::Scalar;

// The string attributes, in the order they are checked; index 0 is the schema.
struct StringAttr {
  const char* object;
  const char* name;
};
constexpr StringAttr kStringAttrs[] = {{"/", "schema"},     {"/", "model_sha256"},     {"/", "created_utc"},
                                       {"/", "generator"},  {"/", "model_config"},     {"/lever_arms", "source"}};
constexpr std::size_t kNumStringAttrs = std::size(kStringAttrs);

std::string where_of(const StringAttr& a) { return std::string(a.object == std::string_view("/") ? "/" : a.object); }

// ---------------------------------------------------------------- validation

void check_axis(const std::vector<double>& axis, const std::string& label, const std::string& name, double lo,
                double hi) {
  if (axis.size() < 2) fail(label, name + " needs at least 2 entries, has " + std::to_string(axis.size()));
  if (axis.size() > kMaxAxisLength)
    fail(label, name + " has " + std::to_string(axis.size()) + " entries, more than the cap of " +
                    std::to_string(kMaxAxisLength));
  for (std::size_t i = 0; i < axis.size(); ++i) {
    if (!std::isfinite(axis[i])) fail(label, name + "[" + std::to_string(i) + "] is not finite");
    if (axis[i] < lo || axis[i] > hi)
      fail(label, name + "[" + std::to_string(i) + "] = " + std::to_string(axis[i]) + " is outside [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
    if (i > 0 && !(axis[i] > axis[i - 1]))
      fail(label, name + " is not strictly increasing at index " + std::to_string(i));
  }
}

std::string shape_text(Eigen::Index r, Eigen::Index c) { return std::to_string(r) + "x" + std::to_string(c); }

void check_shape(Eigen::Index rows, Eigen::Index cols, std::size_t n_theta, std::size_t n_alpha,
                 const std::string& label, const std::string& path) {
  if (static_cast<std::size_t>(rows) != n_theta || static_cast<std::size_t>(cols) != n_alpha)
    fail(label, path + " has shape " + shape_text(rows, cols) + ", expected " +
                    shape_text(Eigen::Index(n_theta), Eigen::Index(n_alpha)));
}

// At a converged node a force is a real magnitude (finite, >= 0); elsewhere it may hold anything.
void check_forces(const RowMatrixXd& force, const RowMatrixXu8& converged, const std::string& label,
                  const std::string& path, const std::string& converged_path) {
  for (Eigen::Index i = 0; i < converged.rows(); ++i)
    for (Eigen::Index j = 0; j < converged.cols(); ++j) {
      const std::string at = "[" + std::to_string(i) + "," + std::to_string(j) + "]";
      if (converged(i, j) > 1) fail(label, converged_path + at + " is not 0 or 1");
      if (converged(i, j) == 0) continue;
      if (!std::isfinite(force(i, j))) fail(label, path + at + " is NaN or infinite at a converged node");
      if (force(i, j) < 0.0)
        fail(label, path + at + " = " + std::to_string(force(i, j)) + " N is negative at a converged node");
    }
}

// A solve's converged flags (its Role::converged field), which qualify its forces.
struct Flags {
  const char* name;
  const RowMatrixXu8* values;
};
Flags flags_of(const MuscleTable& m, Solve solve) {
  Flags out{"", nullptr};
  for_each_node_field([&](const auto& f) {
    if constexpr (std::is_same_v<ScalarOf<std::decay_t<decltype(f)>>, std::uint8_t>)
      if (f.role == Role::converged && f.solve == solve) out = {f.name, &(m.*f.table)};
  });
  return out;
}

template <typename Field>
void check_node_shape(const Field& f, const MuscleTable& m, std::size_t n_theta, std::size_t n_alpha,
                      const std::string& label, const std::string& g) {
  const auto& v = m.*f.table;
  if (f.presence == Presence::optional && v.size() == 0) return;
  if (f.width == 1) return check_shape(v.rows(), v.cols(), n_theta, n_alpha, label, g + f.name);
  if (static_cast<std::size_t>(v.rows()) != n_theta * n_alpha || v.cols() != f.width)
    fail(label, g + f.name + " does not have shape " + shape_text(Eigen::Index(n_theta), Eigen::Index(n_alpha)) +
                    "x" + std::to_string(f.width));
}

// A force comes with its solve's flags, and is a real magnitude wherever they are 1.
template <typename Field>
void check_node_force(const Field& f, const MuscleTable& m, const std::string& label, const std::string& g) {
  if constexpr (std::is_same_v<ScalarOf<Field>, double>) {
    if (f.role != Role::force) return;
    const Flags flags = flags_of(m, f.solve);
    if (((m.*f.table).size() > 0) != (flags.values->size() > 0))
      fail(label, g + f.name + " and " + flags.name + " must come together");
    if (flags.values->size() > 0) check_forces(m.*f.table, *flags.values, label, g + f.name, g + flags.name);
  }
}

// Warm-start states sit at distinct converged nodes of the grid, in θ-major order, and are finite.
void check_warm_states(const MuscleTable& m, std::size_t n_theta, const std::string& label, const std::string& g) {
  const RowMatrixXi32& node = m.warm_state_node;
  if (node.size() == 0 && m.warm_state.empty()) return;
  const std::size_t n = std::size_t(node.rows());
  const std::size_t values = n * std::size_t(std::max(m.warm_state_size, 0));
  if (node.cols() != 2 || n == 0 || m.warm_state_size < 1 || values > kMaxWarmStateValues ||
      m.warm_state.size() != values)
    fail(label, g + "warm_state and " + g + "warm_state_node must come together, with shapes [n, size] and [n, 2]");
  const auto n_alpha = static_cast<std::int64_t>(m.alpha.size());
  std::int64_t previous = -1;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t i = node(Eigen::Index(k), 0), j = node(Eigen::Index(k), 1);
    const std::string row = g + "warm_state_node[" + std::to_string(k) + "]";
    if (i < 0 || i >= std::int64_t(n_theta) || j < 0 || j >= n_alpha) fail(label, row + " is not a node of the grid");
    if (i * n_alpha + j <= previous) fail(label, row + " does not follow the node before it in theta-major order");
    previous = i * n_alpha + j;
    if (m.converged(Eigen::Index(i), Eigen::Index(j)) != 1) fail(label, row + " is a node that did not converge");
  }
  for (std::size_t v = 0; v < m.warm_state.size(); ++v)
    if (!std::isfinite(m.warm_state[v]))
      fail(label, g + "warm_state[" + std::to_string(v / std::size_t(m.warm_state_size)) + "] is not finite");
}

void check_muscle(const MuscleTable& m, std::size_t n_theta, const std::string& label, const std::string& muscle) {
  const std::string g = "/" + muscle + "/";
  check_axis(m.alpha, label, g + "alpha", 0.0, 1.0);
  const auto n_alpha = m.alpha.size();
  for_each_node_field_required_first([&](const auto& f) { check_node_shape(f, m, n_theta, n_alpha, label, g); });
  for_each_node_field_required_first([&](const auto& f) { check_node_force(f, m, label, g); });
  const std::size_t n_field = n_theta * n_alpha * static_cast<std::size_t>(std::max(m.n_elements, 0)) * 27;
  for (const FibreField& f : kFibreFields) {
    const auto& v = m.*f.table;
    if (!v.empty() && (m.n_elements <= 0 || m.n_elements > kMaxMuscleElements || v.size() != n_field))
      fail(label, g + f.name + " does not have shape " + shape_text(Eigen::Index(n_theta), Eigen::Index(n_alpha)) +
                      "x" + std::to_string(m.n_elements) + "x27 with at most " +
                      std::to_string(kMaxMuscleElements) + " elements");
  }
  check_warm_states(m, n_theta, label, g);
}

void check_lever_arms(const LeverArmTable& la, const std::vector<double>& theta_deg, const std::string& label) {
  check_axis(la.theta_deg, label, "/lever_arms/theta_deg", 0.0, kMaxTableTheta_deg);
  if (la.biceps_mm.size() != la.theta_deg.size() || la.triceps_mm.size() != la.theta_deg.size())
    fail(label, "/lever_arms datasets differ in length from /lever_arms/theta_deg");
  for (const auto& [name, arm] : {std::pair{"/lever_arms/biceps_mm", &la.biceps_mm},
                                  std::pair{"/lever_arms/triceps_mm", &la.triceps_mm}})
    for (std::size_t i = 0; i < arm->size(); ++i)
      if (!std::isfinite((*arm)[i]) || std::abs((*arm)[i]) > kMaxLeverArm_mm)
        fail(label, std::string(name) + "[" + std::to_string(i) + "] = " + std::to_string((*arm)[i]) +
                        " mm is not a finite lever arm within +-" + std::to_string(int(kMaxLeverArm_mm)) + " mm");
  if (!std::isfinite(la.forearm_length_mm) || la.forearm_length_mm < kMinForearmLength_mm ||
      la.forearm_length_mm > kMaxForearmLength_mm)
    fail(label, "/lever_arms@forearm_length_mm = " + std::to_string(la.forearm_length_mm) + " is outside [" +
                    std::to_string(int(kMinForearmLength_mm)) + ", " + std::to_string(int(kMaxForearmLength_mm)) +
                    "] mm");
  if (la.source != "paper-polynomial" && la.source != "model-geometry")
    fail(label, "/lever_arms@source is \"" + la.source + "\", expected \"paper-polynomial\" or \"model-geometry\"");
  // Sampled lever arms are interpolated, not extrapolated: they must span the force grid.
  if (la.source == "model-geometry" &&
      (la.theta_deg.front() > theta_deg.front() || la.theta_deg.back() < theta_deg.back()))
    fail(label,
         "/lever_arms/theta_deg does not cover /grid/theta_deg (model-geometry lever arms would be extrapolated)");
}

void check_version(double version, const std::string& label) {
  if (!std::isfinite(version) || version != std::floor(version))
    fail(label, "/@schema_version is not an integer");
  if (version > kTableSchemaVersion)
    fail(label, "schema_version " + std::to_string(static_cast<long long>(std::min(version, 1e18))) +
                    " is newer than supported version " + std::to_string(kTableSchemaVersion));
  if (version < kOldestTableSchemaVersion)
    fail(label, "schema_version " + std::to_string(static_cast<long long>(std::max(version, -1e18))) +
                    " is invalid");
}

// ---------------------------------------------------------------- reading: datasets

bool path_exists(hid_t file, const std::string& path) {
  // H5Lexists needs every intermediate group to exist, so walk the path.
  std::size_t pos = 1;
  while (true) {
    const auto next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) return true;
    pos = next + 1;
  }
}

// One open dataset with what its header declares, checked before any data is read.
struct Dataset {
  Handle handle;
  std::vector<hsize_t> dims;
  H5T_class_t type_class;
};

class TableReader {
 public:
  TableReader(hid_t file, std::string label, int version) : file_(file), label_(std::move(label)), version_(version) {}

  bool has(const std::string& path) const { return path_exists(file_, path); }
  const std::string& label() const { return label_; }

  // Opens path and checks its type class and rank; for v2, also that it carries Fletcher-32.
  Dataset open(const std::string& path, H5T_class_t want_class, std::size_t rank) const {
    if (!has(path)) fail(label_, "missing dataset " + path);
    Handle d(H5Dopen2(file_, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.ok()) fail(label_, "cannot open dataset " + path);
    Handle type(H5Dget_type(d.get()), H5Tclose);
    const H5T_class_t cls = type.ok() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
    if (cls != want_class)
      fail(label_, path + " has the wrong type (expected " + (want_class == H5T_FLOAT ? "a float" : "an integer") +
                       " type)");
    Handle space(H5Dget_space(d.get()), H5Sclose);
    const int n = space.ok() ? H5Sget_simple_extent_ndims(space.get()) : -1;
    if (n != int(rank)) fail(label_, path + " must have rank " + std::to_string(rank) + ", has " + std::to_string(n));
    std::vector<hsize_t> dims(rank);
    if (H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0) fail(label_, "cannot read the shape of " + path);
    if (version_ >= 2 && element_count(dims) > 0) require_checksum(d.get(), path);
    return {std::move(d), std::move(dims), cls};
  }

  // A 1-D float64 axis of 2 to kMaxAxisLength entries (the cap is checked before allocating).
  std::vector<double> axis(const std::string& path) const {
    Dataset d = open(path, H5T_FLOAT, 1);
    if (d.dims[0] > kMaxAxisLength)
      fail(label_, path + " declares " + std::to_string(d.dims[0]) + " entries, more than the cap of " +
                       std::to_string(kMaxAxisLength));
    std::vector<double> v(d.dims[0]);
    read(d, H5T_NATIVE_DOUBLE, v.data(), path);
    return v;
  }

  // A 1-D float64 dataset of exactly n entries.
  std::vector<double> vector(const std::string& path, std::size_t n) const {
    Dataset d = open(path, H5T_FLOAT, 1);
    expect_dims(d, {n}, path);
    std::vector<double> v(n);
    read(d, H5T_NATIVE_DOUBLE, v.data(), path);
    return v;
  }

  RowMatrixXd real_matrix(const std::string& path, std::size_t n_theta, std::size_t n_alpha) const {
    Dataset d = open(path, H5T_FLOAT, 2);
    expect_dims(d, {n_theta, n_alpha}, path);
    RowMatrixXd m(static_cast<Eigen::Index>(n_theta), static_cast<Eigen::Index>(n_alpha));
    read(d, H5T_NATIVE_DOUBLE, m.data(), path);
    return m;
  }

  // An integer [n_theta, n_alpha] flag dataset holding 0 or 1. Read as int64 so that no value
  // is clipped into range by the conversion (HDF5 clamps out-of-range integers).
  RowMatrixXu8 flag_matrix(const std::string& path, std::size_t n_theta, std::size_t n_alpha) const {
    Dataset d = open(path, H5T_INTEGER, 2);
    expect_dims(d, {n_theta, n_alpha}, path);
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> raw(static_cast<Eigen::Index>(n_theta),
                                                                                      static_cast<Eigen::Index>(n_alpha));
    read(d, H5T_NATIVE_INT64, raw.data(), path);
    for (Eigen::Index k = 0; k < raw.size(); ++k)
      if (raw.data()[k] != 0 && raw.data()[k] != 1)
        fail(label_, path + "[" + std::to_string(k / raw.cols()) + "," + std::to_string(k % raw.cols()) +
                         "] is not 0 or 1");
    return raw.cast<std::uint8_t>();
  }

  RowMatrixXi32 int_matrix(const std::string& path, std::size_t n_theta, std::size_t n_alpha) const {
    Dataset d = open(path, H5T_INTEGER, 2);
    expect_dims(d, {n_theta, n_alpha}, path);
    RowMatrixXi32 m(static_cast<Eigen::Index>(n_theta), static_cast<Eigen::Index>(n_alpha));
    read(d, H5T_NATIVE_INT32, m.data(), path);
    return m;
  }

  // A float64 [n_theta, n_alpha, width] dataset, read as one row of width per node.
  RowMatrixXd real_rows(const std::string& path, std::size_t n_theta, std::size_t n_alpha, int width) const {
    Dataset d = open(path, H5T_FLOAT, 3);
    expect_dims(d, {n_theta, n_alpha, hsize_t(width)}, path);
    RowMatrixXd m(Eigen::Index(n_theta * n_alpha), width);
    read(d, H5T_NATIVE_DOUBLE, m.data(), path);
    return m;
  }

  // [n_theta, n_alpha, n_elements, 27] float32, n_elements within the mesh cap; returns n_elements.
  int fibre(const std::string& path, std::size_t n_theta, std::size_t n_alpha, std::vector<float>& out) const {
    Dataset d = open(path, H5T_FLOAT, 4);
    const hsize_t n_elements = d.dims[2];
    if (n_elements < 1 || n_elements > hsize_t(kMaxMuscleElements))
      fail(label_, path + " declares " + std::to_string(n_elements) + " elements, outside [1, " +
                       std::to_string(kMaxMuscleElements) + "]");
    expect_dims(d, {n_theta, n_alpha, n_elements, 27}, path);
    const std::size_t n_values = n_theta * n_alpha * n_elements * 27;
    if (n_values > kMaxFibreValues)
      fail(label_, path + " declares " + std::to_string(n_values) + " values, more than the cap of " +
                       std::to_string(kMaxFibreValues));
    out.resize(n_values);
    read(d, H5T_NATIVE_FLOAT, out.data(), path);
    return int(n_elements);
  }

  bool has_warm_states(const std::string& g) const { return has(g + "warm_state_node") || has(g + "warm_state"); }

  // int32 [n, 2] nodes and float32 [n, size] states, n at most one per node, n · size within the cap.
  void warm_states(const std::string& g, std::size_t n_nodes, MuscleTable& m) const {
    const std::string nodes = g + "warm_state_node", states = g + "warm_state";
    if (!has_warm_states(g)) return;
    Dataset dn = open(nodes, H5T_INTEGER, 2);
    Dataset ds = open(states, H5T_FLOAT, 2);
    const hsize_t n = ds.dims[0], size = ds.dims[1];
    if (n > n_nodes)
      fail(label_, states + " declares " + std::to_string(n) + " states, more than the grid's " +
                       std::to_string(n_nodes) + " nodes");
    if (size > kMaxWarmStateValues || n * size > kMaxWarmStateValues)
      fail(label_, states + " declares " + dims_text(ds.dims) + " values, more than the cap of " +
                       std::to_string(kMaxWarmStateValues));
    expect_dims(dn, {n, 2}, nodes);
    m.warm_state_node.resize(Eigen::Index(n), 2);
    read(dn, H5T_NATIVE_INT32, m.warm_state_node.data(), nodes);
    m.warm_state_size = int(size);
    m.warm_state.resize(std::size_t(n * size));
    read(ds, H5T_NATIVE_FLOAT, m.warm_state.data(), states);
  }

 private:
  static hsize_t element_count(const std::vector<hsize_t>& dims) {
    hsize_t n = 1;
    for (hsize_t k : dims) n = (k != 0 && n > (hsize_t(1) << 62) / k) ? (hsize_t(1) << 62) : n * k;
    return n;
  }

  std::string dims_text(const std::vector<hsize_t>& dims) const {
    std::string s;
    for (std::size_t k = 0; k < dims.size(); ++k) s += (k ? "x" : "") + std::to_string(dims[k]);
    return s;
  }

  void expect_dims(const Dataset& d, const std::vector<hsize_t>& want, const std::string& path) const {
    if (d.dims != want) fail(label_, path + " has shape " + dims_text(d.dims) + ", expected " + dims_text(want));
  }

  // A v2 file carries Fletcher-32 on every dataset (docs/model.md §9); without it a flipped data bit
  // would go unnoticed, so its absence is refused rather than tolerated.
  void require_checksum(hid_t dset, const std::string& path) const {
    Handle plist(H5Dget_create_plist(dset), H5Pclose);
    unsigned flags = 0;
    std::size_t n_values = 0;
    unsigned filter_config = 0;
    if (!plist.ok() || H5Pget_filter_by_id2(plist.get(), H5Z_FILTER_FLETCHER32, &flags, &n_values, nullptr, 0,
                                            nullptr, &filter_config) < 0)
      fail(label_, path + " has no Fletcher-32 checksum (required by schema version 2)");
  }

  void read(const Dataset& d, hid_t mem_type, void* out, const std::string& path) const {
    if (element_count(d.dims) == 0) return;
    if (H5Dread(d.handle.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
      fail(label_, "cannot read " + path + " (checksum mismatch or corrupt data)");
  }

  hid_t file_;
  std::string label_;
  int version_;
};

// The reading follows the member's element type; the declaration's type agrees with it (node_fields.hpp).
template <typename Field>
void read_node_field(const TableReader& r, const Field& f, const std::string& g, std::size_t n_theta,
                     std::size_t n_alpha, MuscleTable& m) {
  const std::string path = g + f.name;
  if (f.presence == Presence::optional && !r.has(path)) return;
  auto& out = m.*f.table;
  if constexpr (std::is_same_v<ScalarOf<Field>, std::uint8_t>)
    out = r.flag_matrix(path, n_theta, n_alpha);
  else if constexpr (std::is_same_v<ScalarOf<Field>, std::int32_t>)
    out = r.int_matrix(path, n_theta, n_alpha);
  else
    out = f.width == 1 ? r.real_matrix(path, n_theta, n_alpha) : r.real_rows(path, n_theta, n_alpha, f.width);
}

MuscleTable read_muscle(const TableReader& r, const std::string& muscle, std::size_t n_theta, bool warm_states) {
  MuscleTable m;
  const std::string g = "/" + muscle + "/";
  m.alpha = r.axis(g + "alpha");
  const std::size_t n_alpha = m.alpha.size();
  for_each_node_field_required_first([&](const auto& f) { read_node_field(r, f, g, n_theta, n_alpha, m); });
  for (const FibreField& f : kFibreFields) {
    if (!r.has(g + f.name)) continue;
    const int n = r.fibre(g + f.name, n_theta, n_alpha, m.*f.table);
    if (m.n_elements != 0 && n != m.n_elements) fail(r.label(), g + f.name + " has another element count than fibre_stretch");
    m.n_elements = n;
  }
  if (warm_states) r.warm_states(g, n_theta * n_alpha, m);
  return m;
}

// ---------------------------------------------------------------- reading: attributes

// Opens a required attribute holding exactly one value: H5Aread of an array attribute into a
// single value would write past the buffer.
Handle open_single_attr(hid_t obj, const char* name, const std::string& where, const std::string& label) {
  if (H5Aexists(obj, name) <= 0) fail(label, "missing attribute " + where + "@" + name);
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) fail(label, "cannot open attribute " + where + "@" + name);
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    fail(label, "attribute " + where + "@" + name + " must hold a single value, not an array");
  return attr;
}

Handle open_object(hid_t file, const char* object, const std::string& label) {
  if (std::string_view(object) != "/" && !path_exists(file, object)) fail(label, std::string("missing group ") + object);
  Handle obj(H5Oopen(file, object, H5P_DEFAULT), H5Oclose);
  if (!obj.ok()) fail(label, std::string("cannot open ") + object);
  return obj;
}

// Accepts both variable-length (schema v1, h5py's default) and fixed-length strings.
std::string read_string_attr(hid_t obj, const char* name, const std::string& where, const std::string& label) {
  Handle attr = open_single_attr(obj, name, where, label);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) fail(label, "attribute " + where + "@" + name + " is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* raw = nullptr;
    if (H5Aread(attr.get(), mem.get(), &raw) < 0) fail(label, "cannot read attribute " + where + "@" + name);
    std::string s = raw ? raw : "";
    H5free_memory(raw);
    return s;
  }
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0 || size > (std::size_t(1) << 24)) fail(label, "attribute " + where + "@" + name + " has an invalid size");
  std::string s(size, '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), size);
  H5Tset_cset(mem.get(), H5Tget_cset(type.get()));  // HDF5 does not convert between ASCII and UTF-8
  H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);  // NULLTERM would drop the last byte of a null-padded string
  if (H5Aread(attr.get(), mem.get(), s.data()) < 0) fail(label, "cannot read attribute " + where + "@" + name);
  s.erase(std::find(s.begin(), s.end(), '\0'), s.end());  // null-padded or null-terminated
  while (!s.empty() && s.back() == ' ') s.pop_back();     // space-padded
  return s;
}

double read_number_attr(hid_t obj, const char* name, const std::string& where, const std::string& label) {
  Handle attr = open_single_attr(obj, name, where, label);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  const auto cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) fail(label, "attribute " + where + "@" + name + " is not a number");
  double v = 0.0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0) fail(label, "cannot read attribute " + where + "@" + name);
  return v;
}

// A string attribute's value, or the error that reading it raised (reported in check order).
struct AttrResult {
  bool ok = false;
  std::string text;
};
using AttrResults = std::array<AttrResult, kNumStringAttrs>;

AttrResults read_string_attrs_here(hid_t file, const std::string& label) {
  AttrResults out;
  for (std::size_t k = 0; k < kNumStringAttrs; ++k) {
    try {
      Handle obj = open_object(file, kStringAttrs[k].object, label);
      out[k] = {true, read_string_attr(obj.get(), kStringAttrs[k].name, where_of(kStringAttrs[k]), label)};
    } catch (const InputError& e) {
      out[k] = {false, e.what()};
    }
  }
  return out;
}

// True if any string attribute is variable-length (its type, not its value, is inspected).
bool has_variable_length_strings(hid_t file) {
  for (const StringAttr& a : kStringAttrs) {
    if (std::string_view(a.object) != "/" && !path_exists(file, a.object)) continue;
    Handle obj(H5Oopen(file, a.object, H5P_DEFAULT), H5Oclose);
    if (!obj.ok() || H5Aexists(obj.get(), a.name) <= 0) continue;
    Handle attr(H5Aopen(obj.get(), a.name, H5P_DEFAULT), H5Aclose);
    Handle type(attr.ok() ? H5Aget_type(attr.get()) : -1, H5Tclose);
    if (type.ok() && H5Tget_class(type.get()) == H5T_STRING && H5Tis_variable_str(type.get()) > 0) return true;
  }
  return false;
}

void append_u64(std::string& out, std::uint64_t n) { out.append(reinterpret_cast<const char*>(&n), sizeof n); }

bool take_u64(const std::string& in, std::size_t& pos, std::uint64_t& n) {
  if (in.size() - pos < sizeof n) return false;
  std::memcpy(&n, in.data() + pos, sizeof n);
  pos += sizeof n;
  return true;
}

// libhdf5 1.10 looks variable-length strings up in the global heap by an index it does not
// bound-check (H5HG_read), so one flipped bit in a schema-v1 file crashed the reader. Those
// strings are therefore read in a child process: a crash or a hang there (10 s) is a refused
// file, not a dead program. The parent has no HDF5 handle open on the file while it forks.
AttrResults read_string_attrs_isolated(const std::string& path) {
  IsolatedResult child;
  try {
    child = call_isolated(
        [&] {
          Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
          if (!file.ok()) throw InputError(path + ": cannot open HDF5 file");
          std::string out;
          for (const AttrResult& r : read_string_attrs_here(file.get(), path)) {
            out.push_back(r.ok ? 1 : 0);
            append_u64(out, r.text.size());
            out += r.text;
          }
          return out;
        },
        std::chrono::seconds(10));
  } catch (const InputError& e) {
    fail(path, std::string("cannot read the string attributes in a child process: ") + e.what());
  }
  if (child.status == IsolatedStatus::timed_out)
    fail(path, "reading its string attributes did not finish within 10 s (corrupt file)");
  if (child.status == IsolatedStatus::failed)
    fail(path, "its variable-length string attributes are corrupt (libhdf5 failed reading them)");
  const std::string& bytes = child.bytes;
  AttrResults out;
  std::size_t pos = 0;
  for (AttrResult& r : out) {
    std::uint64_t n = 0;
    if (pos >= bytes.size()) fail(path, "string attributes came back incomplete");
    r.ok = bytes[pos++] == 1;
    if (!take_u64(bytes, pos, n) || bytes.size() - pos < n) fail(path, "string attributes came back incomplete");
    r.text = bytes.substr(pos, n);
    pos += n;
  }
  return out;
}

const std::string& value_of(const AttrResult& r) {
  if (!r.ok) throw InputError(r.text);
  return r.text;
}

// ---------------------------------------------------------------- writing

// File and memory types of a node field's elements, little-endian on disk.
std::pair<hid_t, hid_t> hdf5_types(ElementType type) {
  switch (type) {
    case ElementType::uint8: return {H5T_STD_U8LE, H5T_NATIVE_UINT8};
    case ElementType::int32: return {H5T_STD_I32LE, H5T_NATIVE_INT32};
    case ElementType::float64: break;
  }
  return {H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE};
}

class Writer {
 public:
  Writer(hid_t file, const TableWriteOptions& options, std::string label)
      : file_(file), options_(options), label_(std::move(label)) {}

  const TableWriteOptions& options() const { return options_; }

  bool wanted(const std::string& path) const {
    return std::find(options_.omit_datasets.begin(), options_.omit_datasets.end(), path) ==
           options_.omit_datasets.end();
  }

  void group(const std::string& path) {
    Handle g(H5Gcreate2(file_, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) fail(label_, "cannot create group " + path);
  }

  // Schema v2: chunked with a Fletcher-32 checksum (after any compression, so it covers the
  // bytes on disk). chunk empty: one chunk holding the whole dataset.
  Handle creation_plist(const std::string& path, const std::vector<hsize_t>& dims, std::vector<hsize_t> chunk,
                        bool compress) const {
    Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    const bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t n) { return n == 0; });
    if (options_.legacy_v1 ? !compress : empty) return plist;  // v1 compressed only the fibre fields
    if (chunk.empty()) chunk = dims;
    bool ok = H5Pset_chunk(plist.get(), int(chunk.size()), chunk.data()) >= 0;
    if (compress) ok = ok && H5Pset_shuffle(plist.get()) >= 0 && H5Pset_deflate(plist.get(), 4) >= 0;
    if (!options_.legacy_v1 && !options_.no_checksums) ok = ok && H5Pset_fletcher32(plist.get()) >= 0;
    if (!ok) fail(label_, "cannot set the chunked layout and checksum of " + path);
    return plist;
  }

  void dataset(const std::string& path, std::vector<hsize_t> dims, hid_t file_type, hid_t mem_type, const void* data,
               std::vector<hsize_t> chunk = {}, bool compress = false) {
    if (!wanted(path)) return;
    const bool huge = path == options_.huge_dataset;
    if (huge && dims.size() == 4) {
      dims[2] = hsize_t(kMaxMuscleElements);
      chunk = {1, 1, 1, 27};
    } else if (huge) {
      dims.assign(dims.size(), dims.size() == 1 ? hsize_t(1) << 40 : hsize_t(1) << 20);
      chunk.assign(dims.size(), 1);
    }
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    Handle plist = creation_plist(path, dims, chunk, compress);
    Handle d(H5Dcreate2(file_, path.c_str(), file_type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
             H5Dclose);
    if (!d.ok()) fail(label_, "cannot create dataset " + path);
    const bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t n) { return n == 0; });
    if (!empty && !huge && H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      fail(label_, "cannot write dataset " + path);
  }

  void vector(const std::string& path, const std::vector<double>& v) {
    dataset(path, {v.size()}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data());
  }

  bool wanted_attr(const std::string& where, const char* name) const {
    const std::string key = where + "@" + name;
    return std::find(options_.omit_attributes.begin(), options_.omit_attributes.end(), key) ==
           options_.omit_attributes.end();
  }

  // Scalar, or the same value twice under the array_attributes test hook.
  Handle attr_space() const {
    const hsize_t two = 2;
    return options_.array_attributes ? Handle(H5Screate_simple(1, &two, nullptr), H5Sclose)
                                     : Handle(H5Screate(H5S_SCALAR), H5Sclose);
  }

  // Schema v2: fixed-length, null-padded UTF-8 (kept in the object header, not the global heap).
  void string_attr(hid_t obj, const std::string& where, const char* name, const std::string& value) {
    if (!wanted_attr(where, name)) return;
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    Handle space = attr_space();
    if (!options_.legacy_v1) {
      H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1));
      H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
      H5Tset_cset(type.get(), options_.fixed_length_ascii ? H5T_CSET_ASCII : H5T_CSET_UTF8);
      Handle a(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
      std::string padded = value.empty() ? std::string(1, '\0') : value;
      if (options_.array_attributes) padded += padded;
      if (!a.ok() || H5Awrite(a.get(), type.get(), padded.data()) < 0) fail(label_, std::string("cannot write @") + name);
      return;
    }
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    Handle a(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const char* raw[2] = {value.c_str(), value.c_str()};
    if (!a.ok() || H5Awrite(a.get(), type.get(), raw) < 0) fail(label_, std::string("cannot write @") + name);
  }

  void number_attr(hid_t obj, const std::string& where, const char* name, hid_t file_type, hid_t mem_type,
                   const void* value) {
    if (!wanted_attr(where, name)) return;
    Handle space = attr_space();
    Handle a(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const std::size_t size = H5Tget_size(mem_type);
    std::vector<unsigned char> twice(2 * size);  // the value, repeated for an array attribute
    std::memcpy(twice.data(), value, size);
    std::memcpy(twice.data() + size, value, size);
    if (!a.ok() || H5Awrite(a.get(), mem_type, twice.data()) < 0) fail(label_, std::string("cannot write @") + name);
  }

  // Width-1 fields have the matrix's own shape; wider ones are [n_theta, n_alpha, width] on
  // force_N's grid (a test table written unvalidated may have any shapes).
  template <typename Field>
  void node_field(const std::string& g, const Field& f, const MuscleTable& m) {
    const auto& v = m.*f.table;
    if (f.presence == Presence::optional && v.size() == 0) return;
    auto [file_type, mem_type] = hdf5_types(f.type);
    if (options_.converged_as_float && std::string_view(f.name) == "converged") file_type = H5T_IEEE_F64LE;
    std::vector<hsize_t> dims = {hsize_t(v.rows()), hsize_t(v.cols())};
    if (f.width > 1) dims = {hsize_t(m.force_N.rows()), hsize_t(m.force_N.cols()), hsize_t(f.width)};
    dataset(g + f.name, dims, file_type, mem_type, v.data());
  }

  void muscle(const std::string& name, const MuscleTable& m) {
    const std::string g = "/" + name + "/";
    group("/" + name);
    vector(g + "alpha", m.alpha);
    for_each_node_field_required_first([&](const auto& f) { node_field(g, f, m); });
    const hsize_t n_theta = hsize_t(m.force_N.rows()), n_alpha = hsize_t(m.force_N.cols());
    // One chunk per (θ, α) node, so a reader of one state decompresses only that state.
    for (const FibreField& f : kFibreFields)
      if (!(m.*f.table).empty()) {
        const hsize_t n_el = hsize_t(m.n_elements);
        dataset(g + f.name, {n_theta, n_alpha, n_el, 27}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, (m.*f.table).data(),
                {1, 1, n_el, 27}, true);
      }
    // One chunk per state, as for the fibre fields: a live solve reads one.
    if (m.warm_state_node.size() > 0 || !m.warm_state.empty()) {
      // Each dataset's rows from its own data (a test table written unvalidated may disagree).
      const hsize_t size = hsize_t(std::max(m.warm_state_size, 1));
      dataset(g + "warm_state_node", {hsize_t(m.warm_state_node.rows()), hsize_t(m.warm_state_node.cols())},
              H5T_STD_I32LE, H5T_NATIVE_INT32, m.warm_state_node.data());
      dataset(g + "warm_state", {hsize_t(m.warm_state.size()) / size, size}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT,
              m.warm_state.data(), {1, size}, true);
    }
  }

 private:
  hid_t file_;
  const TableWriteOptions& options_;
  std::string label_;
};

void write_contents(hid_t f, const ForceTable& t, Writer& w) {
  w.group("/grid");
  w.vector("/grid/theta_deg", t.theta_deg);
  w.muscle("biceps", t.biceps);
  w.muscle("triceps", t.triceps);
  w.group("/lever_arms");
  w.vector("/lever_arms/theta_deg", t.lever_arms.theta_deg);
  w.vector("/lever_arms/biceps_mm", t.lever_arms.biceps_mm);
  w.vector("/lever_arms/triceps_mm", t.lever_arms.triceps_mm);
  {
    Handle la(H5Gopen2(f, "/lever_arms", H5P_DEFAULT), H5Gclose);
    w.number_attr(la.get(), "/lever_arms", "forearm_length_mm", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  &t.lever_arms.forearm_length_mm);
    w.string_attr(la.get(), "/lever_arms", "source", t.lever_arms.source);
  }
  // Last, so that a file cut short anywhere above has no schema and is never read as a table.
  Handle root(H5Gopen2(f, "/", H5P_DEFAULT), H5Gclose);
  w.string_attr(root.get(), "/", "model_sha256", t.model_sha256);
  w.string_attr(root.get(), "/", "created_utc", t.created_utc);
  w.string_attr(root.get(), "/", "generator", t.generator);
  w.string_attr(root.get(), "/", "model_config", t.model_config);
  const int version = t.schema_version;
  const double float_version = w.options().schema_version_as_float;
  if (float_version != 0.0)
    w.number_attr(root.get(), "/", "schema_version", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &float_version);
  else
    w.number_attr(root.get(), "/", "schema_version", H5T_STD_I32LE, H5T_NATIVE_INT, &version);
  w.string_attr(root.get(), "/", "schema", t.schema);
}

herr_t collect_dataset(hid_t group, const char* name, const H5L_info_t*, void* out) {
  Handle obj(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
  if (obj.ok() && H5Iget_type(obj.get()) == H5I_DATASET)
    static_cast<std::vector<std::string>*>(out)->push_back(std::string("/") + name);
  return 0;
}

}  // namespace

void validate_table(const ForceTable& t, const std::string& label) {
  if (t.schema != kTableSchema) fail(label, "schema is \"" + t.schema + "\", expected \"" + kTableSchema + "\"");
  check_version(double(t.schema_version), label);
  check_axis(t.theta_deg, label, "/grid/theta_deg", 0.0, kMaxTableTheta_deg);
  check_muscle(t.biceps, t.theta_deg.size(), label, "biceps");
  check_muscle(t.triceps, t.theta_deg.size(), label, "triceps");
  check_lever_arms(t.lever_arms, t.theta_deg, label);
}

namespace {

// A table file opened for reading, with its root attributes read and checked.
struct OpenedTable {
  Handle file;
  ForceTable header;  // schema .. model_config; no data
  AttrResult lever_arm_source;  // taken after the lever-arm datasets, in read_table's check order
};

OpenedTable open_table(const std::string& path) {
  silence_hdf5();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    fail(path, errno == ENOENT ? "no such file" : std::string("cannot open: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) fail(path, "is not a regular file");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "not an HDF5 file");
  auto open_file = [&] {
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) fail(path, "cannot open HDF5 file");
    return file;
  };
  AttrResults strings;
  bool variable_length = false;
  {
    Handle file = open_file();
    Handle root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose);
    // The schema is checked before anything else, so a foreign file gets the clearest message.
    if (H5Aexists(root.get(), "schema") <= 0)
      fail(path, "missing attribute /@schema: not an elbow force table, or one whose writing did not finish");
    variable_length = has_variable_length_strings(file.get());
    if (!variable_length) strings = read_string_attrs_here(file.get(), path);
  }
  if (variable_length) strings = read_string_attrs_isolated(path);

  const std::string schema = value_of(strings[0]);
  if (schema != kTableSchema) fail(path, "schema is \"" + schema + "\", expected \"" + kTableSchema + "\"");
  OpenedTable o{open_file(), {}, strings[5]};
  ForceTable& t = o.header;
  t.schema = schema;
  {
    Handle root(H5Gopen2(o.file.get(), "/", H5P_DEFAULT), H5Gclose);
    const double version = read_number_attr(root.get(), "schema_version", "/", path);
    check_version(version, path);
    t.schema_version = static_cast<int>(version);
  }
  if (t.schema_version >= 2 && variable_length)
    fail(path, "has variable-length string attributes, which schema version 2 does not allow");
  t.model_sha256 = value_of(strings[1]);
  t.created_utc = value_of(strings[2]);
  t.generator = value_of(strings[3]);
  t.model_config = value_of(strings[4]);
  return o;
}

}  // namespace

ForceTable read_table(const std::string& path, WarmStateRead warm) {
  OpenedTable o = open_table(path);
  ForceTable t = std::move(o.header);
  const TableReader r(o.file.get(), path, t.schema_version);
  const bool with_states = warm == WarmStateRead::with_table;
  t.theta_deg = r.axis("/grid/theta_deg");
  t.biceps = read_muscle(r, "biceps", t.theta_deg.size(), with_states);
  t.triceps = read_muscle(r, "triceps", t.theta_deg.size(), with_states);
  t.lever_arms.theta_deg = r.axis("/lever_arms/theta_deg");
  t.lever_arms.biceps_mm = r.vector("/lever_arms/biceps_mm", t.lever_arms.theta_deg.size());
  t.lever_arms.triceps_mm = r.vector("/lever_arms/triceps_mm", t.lever_arms.theta_deg.size());
  {
    Handle la = open_object(o.file.get(), "/lever_arms", path);
    t.lever_arms.forearm_length_mm = read_number_attr(la.get(), "forearm_length_mm", "/lever_arms", path);
  }
  t.lever_arms.source = value_of(o.lever_arm_source);
  if (!with_states && (r.has_warm_states("/biceps/") || r.has_warm_states("/triceps/")))
    t.warm_states_left_in = path;
  validate_table(t, path);
  return t;
}

bool read_warm_states(const std::string& path, ForceTable& t) {
  // A path that holds no table any more (removed, or renamed over by another file) has no
  // states of this one; nor has another table renamed over it (a regenerated one).
  std::optional<OpenedTable> opened;
  try {
    opened.emplace(open_table(path));
  } catch (const InputError&) {
    return false;
  }
  const OpenedTable& o = *opened;
  const ForceTable& h = o.header;
  if (h.model_sha256 != t.model_sha256 || h.created_utc != t.created_utc || h.schema_version != t.schema_version)
    return false;
  const TableReader r(o.file.get(), path, h.schema_version);
  const std::array<std::pair<MuscleTable*, std::string>, 2> muscles{{{&t.biceps, "/biceps/"}, {&t.triceps, "/triceps/"}}};
  if (r.axis("/grid/theta_deg") != t.theta_deg) return false;
  for (const auto& [m, g] : muscles)
    if (r.axis(g + "alpha") != m->alpha) return false;
  // Both muscles read and checked before either is changed: on a throw, t is as it was.
  std::array<MuscleTable, 2> read;
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& [m, g] = muscles[k];
    read[k].alpha = m->alpha;
    read[k].converged = m->converged;
    r.warm_states(g, t.theta_deg.size() * m->alpha.size(), read[k]);
    check_warm_states(read[k], t.theta_deg.size(), path, g);
  }
  for (std::size_t k = 0; k < 2; ++k) {
    MuscleTable& m = *muscles[k].first;
    m.warm_state_node = std::move(read[k].warm_state_node);
    m.warm_state_size = read[k].warm_state_size;
    m.warm_state = std::move(read[k].warm_state);
  }
  t.warm_states_left_in.clear();
  return true;
}

ForceTable warm_state_request(const ForceTable& t) {
  ForceTable r;
  r.schema_version = t.schema_version;
  r.model_sha256 = t.model_sha256;
  r.created_utc = t.created_utc;
  r.theta_deg = t.theta_deg;
  r.warm_states_left_in = t.warm_states_left_in;
  for (auto [from, to] : {std::pair{&t.biceps, &r.biceps}, std::pair{&t.triceps, &r.triceps}}) {
    to->alpha = from->alpha;
    to->converged = from->converged;
  }
  return r;
}

void write_table(const std::string& path, const ForceTable& t, const TableWriteOptions& options) {
  // Written as it is, the table would lose its warm-start states without a word.
  if (!t.warm_states_left_in.empty())
    throw std::logic_error("write_table: the warm-start states are still in " + t.warm_states_left_in);
  silence_hdf5();
  check_output_path(path);
  if (options.validate) validate_table(t, path);
  remove_stale_temporaries(path);
  const std::string tmp = temporary_path(path);
  {
    // Schema v2 uses the 1.10 file format: superblock, object headers and chunk indexes then
    // carry checksums of their own, so flipped metadata bits are read errors too.
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!options.legacy_v1 && H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110) < 0)
      fail(path, "cannot select the HDF5 1.10 file format");
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl.get()), H5Fclose);
    if (!file.ok()) fail(path, "cannot create " + tmp);
    Writer w(file.get(), options, path);
    try {
      write_contents(file.get(), t, w);
      if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) fail(path, "cannot flush " + tmp);
    } catch (...) {
      std::remove(tmp.c_str());
      throw;
    }
  }
  commit_temporary(tmp, path);
}

std::vector<std::string> table_datasets(const std::string& path) {
  silence_hdf5();
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) fail(path, "cannot open HDF5 file");
  std::vector<std::string> out;
  if (H5Lvisit(file.get(), H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &out) < 0) fail(path, "cannot list its datasets");
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace elbow::eq
