#include "tabulate/column_record.hpp"

#include <cstring>
#include <stdexcept>

#include "common/domain.hpp"
#include "common/errors.hpp"

namespace elbow::model {
namespace {

constexpr std::uint32_t kColumnMagic = 0x324c4f43;  // "COL2"

template <typename T>
void put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Reads fixed-size values off the front of a byte string, refusing to run past its end.
class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  T get() {
    T value;
    take(&value, sizeof(T));
    return value;
  }
  void take(void* out, std::size_t n) {
    if (bytes_.size() - pos_ < n) throw InputError("column record is truncated");
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
  }
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string encode_column(const ColumnResult& c) {
  std::string out;
  put(out, kColumnMagic);
  put(out, std::int32_t(c.muscle));
  put(out, std::int32_t(c.theta_index));
  put(out, std::int32_t(c.n_elements));
  put(out, std::int32_t(c.points.size()));
  put(out, std::uint8_t((c.fields ? 1 : 0) | (c.no_contact ? 2 : 0) | (c.no_contact_fields ? 4 : 0)));
  const std::size_t n_field = std::size_t(c.n_elements) * 27;
  auto put_field = [&](const std::vector<float>& f, bool present) {
    if (!present) return;
    if (f.size() != n_field) throw std::logic_error("encode_column: fibre field of the wrong size");
    out.append(reinterpret_cast<const char*>(f.data()), n_field * sizeof(float));
  };
  for (const PointResult& p : c.points) {
    put(out, p.converged);
    put(out, p.newton_iterations);
    for (double v : {p.force_N, p.hinge_moment_Nmm, p.residual_N, p.contact_force_N, p.contact_normal_integral_N,
                     p.reaction_N[0], p.reaction_N[1], p.reaction_N[2]})
      put(out, v);
    put_field(p.fibre_stretch, c.fields);
    if (c.no_contact) {
      put(out, p.converged_no_contact);
      put(out, p.force_no_contact_N);
    }
    put_field(p.fibre_stretch_no_contact, c.no_contact_fields);
  }
  return out;
}

ColumnResult decode_column(std::string_view bytes) {
  Reader r(bytes);
  if (r.get<std::uint32_t>() != kColumnMagic) throw InputError("column record has a wrong magic number");
  ColumnResult c;
  c.muscle = r.get<std::int32_t>();
  c.theta_index = r.get<std::int32_t>();
  c.n_elements = r.get<std::int32_t>();
  const std::int32_t n_points = r.get<std::int32_t>();
  if (c.muscle < 0 || c.muscle >= int(kMuscleNames.size()) || c.theta_index < 0 || c.n_elements < 0 || n_points < 0 ||
      std::size_t(n_points) > bytes.size())
    throw InputError("column record has an invalid header");
  const auto flags = r.get<std::uint8_t>();
  c.fields = flags & 1;
  c.no_contact = flags & 2;
  c.no_contact_fields = flags & 4;
  if (flags > 7 || (c.fields || c.no_contact_fields) != (c.n_elements > 0) || (c.no_contact_fields && !c.no_contact))
    throw InputError("column record has invalid flags");
  // Checked before any allocation, so a corrupt header cannot ask for gigabytes.
  const std::size_t per_point = 1 + 4 + 8 * 8 + (c.no_contact ? 9 : 0) +
                                std::size_t(c.n_elements) * 27 * sizeof(float) *
                                    ((c.fields ? 1 : 0) + (c.no_contact_fields ? 1 : 0));
  if (std::size_t(n_points) * per_point > bytes.size()) throw InputError("column record is truncated");
  auto get_field = [&](std::vector<float>& f, bool present) {
    if (!present) return;
    f.resize(std::size_t(c.n_elements) * 27);
    r.take(f.data(), f.size() * sizeof(float));
  };
  c.points.resize(std::size_t(n_points));
  for (PointResult& p : c.points) {
    p.converged = r.get<std::uint8_t>();
    p.newton_iterations = r.get<std::int32_t>();
    p.force_N = r.get<double>();
    p.hinge_moment_Nmm = r.get<double>();
    p.residual_N = r.get<double>();
    p.contact_force_N = r.get<double>();
    p.contact_normal_integral_N = r.get<double>();
    for (double& v : p.reaction_N) v = r.get<double>();
    get_field(p.fibre_stretch, c.fields);
    if (c.no_contact) {
      p.converged_no_contact = r.get<std::uint8_t>();
      p.force_no_contact_N = r.get<double>();
    }
    get_field(p.fibre_stretch_no_contact, c.no_contact_fields);
  }
  if (!r.at_end()) throw InputError("column record has trailing bytes");
  return c;
}

}  // namespace elbow::model
