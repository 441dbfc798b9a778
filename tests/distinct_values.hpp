#pragma once
// Values for round-trip tests of the per-node output fields (equilibrium/node_fields.hpp): a
// value that no other field, node or component shares, so a field read into the wrong place
// shows. Flags alternate so that both 0 and 1 occur.
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace elbow::testing {

template <typename Scalar>
Scalar distinct(int field, std::size_t node, std::size_t component) {
  if constexpr (std::is_same_v<Scalar, std::uint8_t>)
    return Scalar((node + std::size_t(field)) % 2);
  else if constexpr (std::is_same_v<Scalar, std::int32_t>)
    return Scalar(1000 * field + 3 * int(node) + int(component));
  else
    return 1000.0 * field + 3.0 * double(node) + double(component) + 0.125;
}

}  // namespace elbow::testing
