// HDF5 side of the force table (MODEL.md §9). The only translation unit that includes hdf5.h.
#include "equilibrium/table_file.hpp"

#include <hdf5.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <utility>

#include "fe_core/errors.hpp"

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

// ---------------------------------------------------------------- validation

void check_axis(const std::vector<double>& axis, const std::string& label, const std::string& name) {
  if (axis.size() < 2) fail(label, name + " needs at least 2 entries, has " + std::to_string(axis.size()));
  for (std::size_t i = 0; i < axis.size(); ++i) {
    if (!std::isfinite(axis[i])) fail(label, name + "[" + std::to_string(i) + "] is not finite");
    if (i > 0 && !(axis[i] > axis[i - 1]))
      fail(label, name + " is not strictly increasing at index " + std::to_string(i));
  }
}

void check_muscle(const MuscleTable& m, std::size_t n_theta, const std::string& label, const std::string& muscle) {
  check_axis(m.alpha, label, "/" + muscle + "/alpha");
  const auto n_alpha = m.alpha.size();
  auto shape = [](Eigen::Index r, Eigen::Index c) { return std::to_string(r) + "x" + std::to_string(c); };
  const std::string want = shape(static_cast<Eigen::Index>(n_theta), static_cast<Eigen::Index>(n_alpha));
  if (static_cast<std::size_t>(m.force_N.rows()) != n_theta || static_cast<std::size_t>(m.force_N.cols()) != n_alpha)
    fail(label, "/" + muscle + "/force_N has shape " + shape(m.force_N.rows(), m.force_N.cols()) + ", expected " + want);
  if (static_cast<std::size_t>(m.converged.rows()) != n_theta || static_cast<std::size_t>(m.converged.cols()) != n_alpha)
    fail(label, "/" + muscle + "/converged has shape " + shape(m.converged.rows(), m.converged.cols()) + ", expected " +
                    want);
  for (Eigen::Index i = 0; i < m.force_N.rows(); ++i)
    for (Eigen::Index j = 0; j < m.force_N.cols(); ++j) {
      // A non-converged node may hold anything; a converged one must be a real force.
      if (m.converged(i, j) != 0 && !std::isfinite(m.force_N(i, j)))
        fail(label, "/" + muscle + "/force_N[" + std::to_string(i) + "," + std::to_string(j) +
                        "] is NaN or infinite at a converged node");
      if (m.converged(i, j) > 1)
        fail(label, "/" + muscle + "/converged[" + std::to_string(i) + "," + std::to_string(j) + "] is not 0 or 1");
    }
  auto optional = [&](Eigen::Index rows, Eigen::Index cols, const char* name) {
    if (rows * cols == 0) return;  // absent
    if (static_cast<std::size_t>(rows) != n_theta || static_cast<std::size_t>(cols) != n_alpha)
      fail(label, "/" + muscle + "/" + name + " has shape " + shape(rows, cols) + ", expected " + want);
  };
  optional(m.contact_force_N.rows(), m.contact_force_N.cols(), "contact_force_N");
  optional(m.contact_normal_integral_N.rows(), m.contact_normal_integral_N.cols(), "contact_normal_integral_N");
  optional(m.hinge_moment_Nmm.rows(), m.hinge_moment_Nmm.cols(), "hinge_moment_Nmm");
  optional(m.residual_norm.rows(), m.residual_norm.cols(), "residual_norm");
  optional(m.newton_iterations.rows(), m.newton_iterations.cols(), "newton_iterations");
  optional(m.force_no_contact_N.rows(), m.force_no_contact_N.cols(), "force_no_contact_N");
  optional(m.converged_no_contact.rows(), m.converged_no_contact.cols(), "converged_no_contact");
  if ((m.force_no_contact_N.size() > 0) != (m.converged_no_contact.size() > 0))
    fail(label, "/" + muscle + "/force_no_contact_N and converged_no_contact must come together");
  for (Eigen::Index i = 0; i < m.converged_no_contact.rows(); ++i)
    for (Eigen::Index j = 0; j < m.converged_no_contact.cols(); ++j) {
      if (m.converged_no_contact(i, j) > 1)
        fail(label, "/" + muscle + "/converged_no_contact[" + std::to_string(i) + "," + std::to_string(j) +
                        "] is not 0 or 1");
      if (m.converged_no_contact(i, j) == 1 && !std::isfinite(m.force_no_contact_N(i, j)))
        fail(label, "/" + muscle + "/force_no_contact_N[" + std::to_string(i) + "," + std::to_string(j) +
                        "] is NaN or infinite at a converged node");
    }
  if (m.reaction_N.size() > 0 &&
      (static_cast<std::size_t>(m.reaction_N.rows()) != n_theta * n_alpha || m.reaction_N.cols() != 3))
    fail(label, "/" + muscle + "/reaction_N does not have shape " + want + "x3");
  const std::size_t n_field = n_theta * n_alpha * static_cast<std::size_t>(std::max(m.n_elements, 0)) * 27;
  for (const auto* f : {&m.fibre_stretch, &m.fibre_stretch_no_contact})
    if (!f->empty() && (m.n_elements <= 0 || f->size() != n_field))
      fail(label, "/" + muscle + "/fibre_stretch does not have shape " + want + "x" + std::to_string(m.n_elements) +
                      "x27");
}

// ---------------------------------------------------------------- reading helpers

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

std::vector<hsize_t> dataset_dims(hid_t dset) {
  Handle space(H5Dget_space(dset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

Handle open_dataset(hid_t file, const std::string& path, const std::string& label) {
  if (!path_exists(file, path)) fail(label, "missing dataset " + path);
  Handle d(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.ok()) fail(label, "cannot open dataset " + path);
  return d;
}

std::vector<double> read_vector(hid_t file, const std::string& path, const std::string& label) {
  Handle d = open_dataset(file, path, label);
  const auto dims = dataset_dims(d.get());
  if (dims.size() != 1) fail(label, path + " must be 1-D, has rank " + std::to_string(dims.size()));
  std::vector<double> v(dims[0]);
  if (!v.empty() && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    fail(label, "cannot read " + path + " as float64");
  return v;
}

template <typename Matrix>
Matrix read_matrix(hid_t file, const std::string& path, hid_t mem_type, const std::string& label) {
  Handle d = open_dataset(file, path, label);
  const auto dims = dataset_dims(d.get());
  if (dims.size() != 2) fail(label, path + " must be 2-D [n_theta, n_alpha], has rank " + std::to_string(dims.size()));
  Matrix m(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  if (m.size() > 0 && H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.data()) < 0)
    fail(label, "cannot read " + path);
  return m;
}

// Accepts both variable-length (h5py default) and fixed-length string attributes (MODEL.md §9).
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

// [n_theta, n_alpha, rest...] datasets read flat; returns the dimensions (empty if absent).
template <typename T>
std::vector<hsize_t> read_optional_flat(hid_t file, const std::string& path, hid_t mem_type, std::size_t rank,
                                        std::vector<T>& out, const std::string& label) {
  if (!path_exists(file, path)) return {};
  Handle d = open_dataset(file, path, label);
  const auto dims = dataset_dims(d.get());
  if (dims.size() != rank) fail(label, path + " must have rank " + std::to_string(rank));
  std::size_t n = 1;
  for (hsize_t k : dims) n *= k;
  out.resize(n);
  if (n > 0 && H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail(label, "cannot read " + path);
  return dims;
}

MuscleTable read_muscle(hid_t file, const std::string& muscle, const std::string& label) {
  MuscleTable m;
  const std::string g = "/" + muscle + "/";
  m.alpha = read_vector(file, g + "alpha", label);
  m.force_N = read_matrix<RowMatrixXd>(file, g + "force_N", H5T_NATIVE_DOUBLE, label);
  m.converged = read_matrix<RowMatrixXu8>(file, g + "converged", H5T_NATIVE_UINT8, label);
  for (auto [name, target] : {std::pair{"contact_force_N", &m.contact_force_N},
                              std::pair{"contact_normal_integral_N", &m.contact_normal_integral_N},
                              std::pair{"hinge_moment_Nmm", &m.hinge_moment_Nmm},
                              std::pair{"residual_norm", &m.residual_norm},
                              std::pair{"force_no_contact_N", &m.force_no_contact_N}})
    if (path_exists(file, g + name)) *target = read_matrix<RowMatrixXd>(file, g + name, H5T_NATIVE_DOUBLE, label);
  if (path_exists(file, g + "converged_no_contact"))
    m.converged_no_contact = read_matrix<RowMatrixXu8>(file, g + "converged_no_contact", H5T_NATIVE_UINT8, label);
  if (path_exists(file, g + "newton_iterations"))
    m.newton_iterations = read_matrix<RowMatrixXi32>(file, g + "newton_iterations", H5T_NATIVE_INT32, label);
  std::vector<double> reaction;
  const auto rdims = read_optional_flat(file, g + "reaction_N", H5T_NATIVE_DOUBLE, 3, reaction, label);
  if (!rdims.empty()) {
    if (rdims[2] != 3) fail(label, g + "reaction_N must be [n_theta, n_alpha, 3]");
    m.reaction_N = Eigen::Map<RowMatrixXd>(reaction.data(), static_cast<Eigen::Index>(rdims[0] * rdims[1]), 3);
  }
  for (auto [name, target] : {std::pair{"fibre_stretch", &m.fibre_stretch},
                              std::pair{"fibre_stretch_no_contact", &m.fibre_stretch_no_contact}}) {
    const auto fdims = read_optional_flat(file, g + name, H5T_NATIVE_FLOAT, 4, *target, label);
    if (fdims.empty()) continue;
    if (fdims[3] != 27) fail(label, g + name + " must be [n_theta, n_alpha, n_elements, 27]");
    m.n_elements = static_cast<int>(fdims[2]);
  }
  return m;
}

// ---------------------------------------------------------------- writing helpers

class Writer {
 public:
  Writer(hid_t file, const TableWriteOptions& options, std::string label)
      : file_(file), options_(options), label_(std::move(label)) {}

  bool wanted(const std::string& path) const {
    return std::find(options_.omit_datasets.begin(), options_.omit_datasets.end(), path) ==
           options_.omit_datasets.end();
  }

  void group(const std::string& path) {
    Handle g(H5Gcreate2(file_, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) fail(label_, "cannot create group " + path);
  }

  void dataset(const std::string& path, const std::vector<hsize_t>& dims, hid_t file_type, hid_t mem_type,
               const void* data) {
    if (!wanted(path)) return;
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    Handle d(H5Dcreate2(file_, path.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose);
    if (!d.ok()) fail(label_, "cannot create dataset " + path);
    const bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t n) { return n == 0; });
    if (!empty && H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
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

  void string_attr(hid_t obj, const std::string& where, const char* name, const std::string& value) {
    if (!wanted_attr(where, name)) return;
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    Handle space = attr_space();
    if (options_.fixed_length_strings) {
      H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1));
      H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
      if (options_.fixed_length_utf8) H5Tset_cset(type.get(), H5T_CSET_UTF8);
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

  void muscle(const std::string& name, const MuscleTable& m) {
    group("/" + name);
    vector("/" + name + "/alpha", m.alpha);
    const std::vector<hsize_t> dims = {static_cast<hsize_t>(m.force_N.rows()), static_cast<hsize_t>(m.force_N.cols())};
    dataset("/" + name + "/force_N", dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, m.force_N.data());
    const std::vector<hsize_t> cdims = {static_cast<hsize_t>(m.converged.rows()),
                                        static_cast<hsize_t>(m.converged.cols())};
    dataset("/" + name + "/converged", cdims, H5T_STD_U8LE, H5T_NATIVE_UINT8, m.converged.data());
    const std::string g = "/" + name + "/";
    for (auto [field, source] : {std::pair{"contact_force_N", &m.contact_force_N},
                                 std::pair{"contact_normal_integral_N", &m.contact_normal_integral_N},
                                 std::pair{"hinge_moment_Nmm", &m.hinge_moment_Nmm},
                                 std::pair{"residual_norm", &m.residual_norm},
                                 std::pair{"force_no_contact_N", &m.force_no_contact_N}})
      if (source->size() > 0)
        dataset(g + field, {hsize_t(source->rows()), hsize_t(source->cols())}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                source->data());
    if (m.converged_no_contact.size() > 0)
      dataset(g + "converged_no_contact", {hsize_t(m.converged_no_contact.rows()), hsize_t(m.converged_no_contact.cols())},
              H5T_STD_U8LE, H5T_NATIVE_UINT8, m.converged_no_contact.data());
    if (m.newton_iterations.size() > 0)
      dataset(g + "newton_iterations", {hsize_t(m.newton_iterations.rows()), hsize_t(m.newton_iterations.cols())},
              H5T_STD_I32LE, H5T_NATIVE_INT32, m.newton_iterations.data());
    if (m.reaction_N.size() > 0)
      dataset(g + "reaction_N", {dims[0], dims[1], 3}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, m.reaction_N.data());
    for (auto [field, source] : {std::pair{"fibre_stretch", &m.fibre_stretch},
                                 std::pair{"fibre_stretch_no_contact", &m.fibre_stretch_no_contact}})
      if (!source->empty()) fibre_dataset(g + field, {dims[0], dims[1], hsize_t(m.n_elements), 27}, source->data());
  }

  // One chunk per (θ, α) node, so a reader of one state decompresses only that state.
  void fibre_dataset(const std::string& path, const std::vector<hsize_t>& dims, const float* data) {
    if (!wanted(path)) return;
    Handle space(H5Screate_simple(4, dims.data(), nullptr), H5Sclose);
    Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    const hsize_t chunk[4] = {1, 1, dims[2], dims[3]};
    if (H5Pset_chunk(plist.get(), 4, chunk) < 0 || H5Pset_shuffle(plist.get()) < 0 ||
        H5Pset_deflate(plist.get(), 4) < 0)
      fail(label_, "cannot set chunked compression for " + path);
    Handle d(H5Dcreate2(file_, path.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
             H5Dclose);
    if (!d.ok()) fail(label_, "cannot create dataset " + path);
    if (H5Dwrite(d.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      fail(label_, "cannot write dataset " + path);
  }

 private:
  hid_t file_;
  const TableWriteOptions& options_;
  std::string label_;
};

}  // namespace

void validate_table(const ForceTable& t, const std::string& label) {
  if (t.schema != kTableSchema) fail(label, "schema is \"" + t.schema + "\", expected \"" + kTableSchema + "\"");
  if (t.schema_version > kTableSchemaVersion)
    fail(label, "schema_version " + std::to_string(t.schema_version) + " is newer than supported version " +
                    std::to_string(kTableSchemaVersion));
  if (t.schema_version < 1) fail(label, "schema_version " + std::to_string(t.schema_version) + " is invalid");
  check_axis(t.theta_deg, label, "/grid/theta_deg");
  check_muscle(t.biceps, t.theta_deg.size(), label, "biceps");
  check_muscle(t.triceps, t.theta_deg.size(), label, "triceps");
  const auto& la = t.lever_arms;
  check_axis(la.theta_deg, label, "/lever_arms/theta_deg");
  if (la.biceps_mm.size() != la.theta_deg.size() || la.triceps_mm.size() != la.theta_deg.size())
    fail(label, "/lever_arms datasets differ in length from /lever_arms/theta_deg");
  for (std::size_t i = 0; i < la.theta_deg.size(); ++i)
    if (!std::isfinite(la.biceps_mm[i]) || !std::isfinite(la.triceps_mm[i]))
      fail(label, "/lever_arms has a non-finite lever arm at index " + std::to_string(i));
  if (!(la.forearm_length_mm > 0.0)) fail(label, "/lever_arms@forearm_length_mm must be positive");
  if (la.source != "paper-polynomial" && la.source != "model-geometry")
    fail(label, "/lever_arms@source is \"" + la.source + "\", expected \"paper-polynomial\" or \"model-geometry\"");
  // Sampled lever arms are interpolated, not extrapolated: they must span the force grid.
  if (la.source == "model-geometry" &&
      (la.theta_deg.front() > t.theta_deg.front() || la.theta_deg.back() < t.theta_deg.back()))
    fail(label,
         "/lever_arms/theta_deg does not cover /grid/theta_deg (model-geometry lever arms would be extrapolated)");
}

ForceTable read_table(const std::string& path) {
  silence_hdf5();
  if (!std::filesystem::exists(path)) fail(path, "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "not an HDF5 file");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) fail(path, "cannot open HDF5 file");
  const hid_t f = file.get();

  ForceTable t;
  {
    Handle root(H5Gopen2(f, "/", H5P_DEFAULT), H5Gclose);
    // Check the schema before anything else, so a foreign file gets the clearest message.
    if (H5Aexists(root.get(), "schema") <= 0)
      fail(path, "missing attribute /@schema: not an elbow force table, or one whose writing did not finish");
    t.schema = read_string_attr(root.get(), "schema", "/", path);
    if (t.schema != kTableSchema) fail(path, "schema is \"" + t.schema + "\", expected \"" + kTableSchema + "\"");
    const double version = read_number_attr(root.get(), "schema_version", "/", path);
    if (version != std::floor(version)) fail(path, "schema_version is not an integer");
    t.schema_version = static_cast<int>(version);
    if (t.schema_version > kTableSchemaVersion)
      fail(path, "schema_version " + std::to_string(t.schema_version) + " is newer than supported version " +
                     std::to_string(kTableSchemaVersion));
    t.model_sha256 = read_string_attr(root.get(), "model_sha256", "/", path);
    t.created_utc = read_string_attr(root.get(), "created_utc", "/", path);
    t.generator = read_string_attr(root.get(), "generator", "/", path);
    t.model_config = read_string_attr(root.get(), "model_config", "/", path);
  }
  t.theta_deg = read_vector(f, "/grid/theta_deg", path);
  t.biceps = read_muscle(f, "biceps", path);
  t.triceps = read_muscle(f, "triceps", path);
  t.lever_arms.theta_deg = read_vector(f, "/lever_arms/theta_deg", path);
  t.lever_arms.biceps_mm = read_vector(f, "/lever_arms/biceps_mm", path);
  t.lever_arms.triceps_mm = read_vector(f, "/lever_arms/triceps_mm", path);
  {
    Handle la(H5Gopen2(f, "/lever_arms", H5P_DEFAULT), H5Gclose);
    t.lever_arms.forearm_length_mm = read_number_attr(la.get(), "forearm_length_mm", "/lever_arms", path);
    t.lever_arms.source = read_string_attr(la.get(), "source", "/lever_arms", path);
  }
  validate_table(t, path);
  return t;
}

void write_table(const std::string& path, const ForceTable& t, const TableWriteOptions& options) {
  silence_hdf5();
  if (options.validate) validate_table(t, path);
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) fail(path, "cannot create " + tmp);
    const hid_t f = file.get();
    Writer w(f, options, path);
    try {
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
      {
        // Last, so that a file cut short anywhere above has no schema and is never read as a table.
        Handle root(H5Gopen2(f, "/", H5P_DEFAULT), H5Gclose);
        w.string_attr(root.get(), "/", "model_sha256", t.model_sha256);
        w.string_attr(root.get(), "/", "created_utc", t.created_utc);
        w.string_attr(root.get(), "/", "generator", t.generator);
        w.string_attr(root.get(), "/", "model_config", t.model_config);
        const int version = t.schema_version;
        w.number_attr(root.get(), "/", "schema_version", H5T_STD_I32LE, H5T_NATIVE_INT, &version);
        w.string_attr(root.get(), "/", "schema", t.schema);
      }
      if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) fail(path, "cannot flush " + tmp);
    } catch (...) {
      std::remove(tmp.c_str());
      throw;
    }
  }
  // Data on disk before the rename makes it visible, so a crash never leaves a torn table under path.
  if (const int fd = ::open(tmp.c_str(), O_RDONLY); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    fail(path, "cannot rename temporary file into place: " + ec.message());
  }
}

}  // namespace elbow::eq
