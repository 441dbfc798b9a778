#include "tabulate/column_record.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "common/domain.hpp"
#include "common/errors.hpp"

namespace elbow::model {
namespace {

constexpr std::uint32_t kColumnMagic = 0x334c4f43;  // "COL3"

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

// A point's bytes: for each solve the column carries, that solve's fields of eq::kNodeFields in
// declaration order, then its fibre field when the column carries it.
constexpr eq::Solve kSolves[] = {eq::Solve::contact, eq::Solve::no_contact};

template <typename Visit>
void for_each_value_of(eq::Solve solve, Visit&& visit) {
  eq::for_each_node_field([&](const auto& f) {
    if (f.solve == solve) visit(f);
  });
}

// Bytes of one point's values of a solve, so decode can check the size before allocating.
std::size_t value_bytes(eq::Solve solve) {
  std::size_t n = 0;
  for_each_value_of(solve, [&](const auto& f) { n += sizeof(std::declval<PointResult&>().*f.value); });
  return n;
}

const eq::FibreField& fibre_of(eq::Solve solve) {
  for (const eq::FibreField& f : eq::kFibreFields)
    if (f.solve == solve) return f;
  throw std::logic_error("column record: no fibre field for a solve");
}

}  // namespace

std::vector<bool> nearest_nodes(const std::vector<double>& axis, const std::vector<double>& targets) {
  std::vector<bool> flags(axis.size(), false);
  if (axis.empty()) return flags;
  for (const double t : targets) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < axis.size(); ++i)
      if (std::abs(axis[i] - t) < std::abs(axis[best] - t)) best = i;
    flags[best] = true;
  }
  return flags;
}

std::string encode_column(const ColumnResult& c) {
  std::string out;
  put(out, kColumnMagic);
  put(out, std::int32_t(c.muscle));
  put(out, std::int32_t(c.theta_index));
  put(out, std::int32_t(c.n_elements));
  put(out, std::int32_t(c.points.size()));
  put(out, std::uint8_t((c.fields ? 1 : 0) | (c.no_contact ? 2 : 0) | (c.no_contact_fields ? 4 : 0)));
  const std::size_t n_field = std::size_t(c.n_elements) * 27;
  for (const PointResult& p : c.points)
    for (eq::Solve solve : kSolves) {
      if (c.carries(solve))
        for_each_value_of(solve, [&](const auto& f) {
          for (std::size_t k = 0; k < std::size_t(f.width); ++k) put(out, eq::component(p.*f.value, k));
        });
      if (!c.carries_fibres(solve)) continue;
      const std::vector<float>& field = p.*fibre_of(solve).value;
      if (field.size() != n_field) throw std::logic_error("encode_column: fibre field of the wrong size");
      out.append(reinterpret_cast<const char*>(field.data()), n_field * sizeof(float));
    }
  put(out, std::int32_t(c.warm_states.size()));
  for (const WarmState& w : c.warm_states) {
    put(out, w.alpha_index);
    put(out, std::int32_t(w.U.size()));
    out.append(reinterpret_cast<const char*>(w.U.data()), w.U.size() * sizeof(float));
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
  std::size_t per_point = 0;
  for (eq::Solve solve : kSolves) {
    if (c.carries(solve)) per_point += value_bytes(solve);
    if (c.carries_fibres(solve)) per_point += std::size_t(c.n_elements) * 27 * sizeof(float);
  }
  if (std::size_t(n_points) * per_point > bytes.size()) throw InputError("column record is truncated");
  c.points.resize(std::size_t(n_points));
  for (PointResult& p : c.points)
    for (eq::Solve solve : kSolves) {
      if (c.carries(solve))
        for_each_value_of(solve, [&](const auto& f) {
          for (std::size_t k = 0; k < std::size_t(f.width); ++k) {
            auto& v = eq::component(p.*f.value, k);
            v = r.get<std::remove_reference_t<decltype(v)>>();
          }
        });
      if (!c.carries_fibres(solve)) continue;
      std::vector<float>& field = p.*fibre_of(solve).value;
      field.resize(std::size_t(c.n_elements) * 27);
      r.take(field.data(), field.size() * sizeof(float));
    }
  const std::int32_t n_warm = r.get<std::int32_t>();
  if (n_warm < 0 || n_warm > n_points) throw InputError("column record has an invalid warm-state count");
  c.warm_states.resize(std::size_t(n_warm));
  std::int32_t previous = -1;
  for (WarmState& w : c.warm_states) {
    w.alpha_index = r.get<std::int32_t>();
    const std::int32_t size = r.get<std::int32_t>();
    // α rising, all of one size (the model's state); that their points converged is the table's rule.
    const bool same_size = previous < 0 || std::size_t(size) == c.warm_states.front().U.size();
    if (w.alpha_index <= previous || w.alpha_index >= n_points || size < 1 ||
        std::size_t(size) * sizeof(float) > bytes.size() || !same_size)
      throw InputError("column record has an invalid warm state");
    previous = w.alpha_index;
    w.U.resize(std::size_t(size));
    r.take(w.U.data(), w.U.size() * sizeof(float));
  }
  if (!r.at_end()) throw InputError("column record has trailing bytes");
  return c;
}

}  // namespace elbow::model
