// The column codec walks the per-node field declaration: every field round-trips, and the
// bytes are the checkpoint layout written out by hand, warm-start states last.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "common/errors.hpp"
#include "equilibrium/node_fields.hpp"
#include "tabulate/column_record.hpp"
#include "tests/distinct_values.hpp"

using namespace elbow::model;
using elbow::testing::distinct;

namespace {

constexpr int kElements = 1;

ColumnResult column(bool no_contact, bool fields) {
  ColumnResult c;
  c.muscle = 1;
  c.theta_index = 4;
  c.n_elements = fields ? kElements : 0;
  c.fields = fields;
  c.no_contact = no_contact;
  c.no_contact_fields = fields && no_contact;
  c.points.resize(3);
  for (std::size_t j = 0; j < c.points.size(); ++j) {
    PointResult& p = c.points[j];
    int index = 0;
    elbow::eq::for_each_node_field([&](const auto& f) {
      for (std::size_t k = 0; k < std::size_t(f.width); ++k) {
        auto& v = elbow::eq::component(p.*f.value, k);
        v = distinct<std::remove_reference_t<decltype(v)>>(index, j, k);
      }
      ++index;
    });
    for (std::size_t i = 0; i < 27 * std::size_t(c.n_elements); ++i) {
      if (c.fields) p.fibre_stretch.push_back(float(j * 100 + i) + 0.5f);
      if (c.no_contact_fields) p.fibre_stretch_no_contact.push_back(float(j * 100 + i) + 0.25f);
    }
  }
  c.warm_states = {{0, {1.5f, -2.25f, 3.0f}}, {2, {4.5f, 5.75f, -6.0f}}};
  return c;
}

template <typename T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// The layout of checkpoint version 9, spelled out field by field, independent of the declaration.
std::string by_hand(const ColumnResult& c) {
  std::string out;
  put(out, std::uint32_t(0x334c4f43));
  for (std::int32_t v : {c.muscle, c.theta_index, c.n_elements, std::int32_t(c.points.size())}) put(out, v);
  put(out, std::uint8_t((c.fields ? 1 : 0) | (c.no_contact ? 2 : 0) | (c.no_contact_fields ? 4 : 0)));
  for (const PointResult& p : c.points) {
    put(out, p.converged);
    put(out, p.newton_iterations);
    for (double v : {p.force_N, p.hinge_moment_Nmm, p.residual_norm, p.contact_force_N, p.contact_normal_integral_N,
                     p.reaction_N[0], p.reaction_N[1], p.reaction_N[2]})
      put(out, v);
    for (float v : p.fibre_stretch) put(out, v);
    if (c.no_contact) {
      put(out, p.converged_no_contact);
      put(out, p.force_no_contact_N);
    }
    for (float v : p.fibre_stretch_no_contact) put(out, v);
  }
  put(out, std::int32_t(c.warm_states.size()));
  for (const WarmState& w : c.warm_states) {
    put(out, w.alpha_index);
    put(out, std::int32_t(w.U.size()));
    for (float v : w.U) put(out, v);
  }
  return out;
}

TEST(ColumnRecord, BytesAreTheCheckpointLayout) {
  for (bool no_contact : {false, true})
    for (bool fields : {false, true}) {
      const ColumnResult c = column(no_contact, fields);
      EXPECT_EQ(encode_column(c), by_hand(c)) << "no_contact " << no_contact << ", fields " << fields;
    }
}

TEST(ColumnRecord, EveryDeclaredFieldRoundTrips) {
  const ColumnResult c = column(true, true);
  const ColumnResult back = decode_column(encode_column(c));
  ASSERT_EQ(back.points.size(), c.points.size());
  for (std::size_t j = 0; j < c.points.size(); ++j) {
    int index = 0;
    elbow::eq::for_each_node_field([&](const auto& f) {
      for (std::size_t k = 0; k < std::size_t(f.width); ++k) {
        const auto got = elbow::eq::component(back.points[j].*f.value, k);
        EXPECT_EQ(got, elbow::eq::component(c.points[j].*f.value, k)) << f.name << " at point " << j;
        EXPECT_EQ(got, distinct<std::decay_t<decltype(got)>>(index, j, k)) << f.name;
      }
      ++index;
    });
    for (const elbow::eq::FibreField& f : elbow::eq::kFibreFields)
      EXPECT_EQ(back.points[j].*f.value, c.points[j].*f.value) << f.name;
  }
  ASSERT_EQ(back.warm_states.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(back.warm_states[k].alpha_index, c.warm_states[k].alpha_index);
    EXPECT_EQ(back.warm_states[k].U, c.warm_states[k].U);
  }
}

TEST(ColumnRecord, NearestNodesFlagEachTargetsNearestNodeAndTheLowerOfATie) {
  const std::vector<double> axis{10, 12, 14, 16, 30};
  EXPECT_EQ(nearest_nodes(axis, {0, 13, 15.5, 100}), (std::vector<bool>{true, true, false, true, true}));
  EXPECT_EQ(nearest_nodes(axis, {}), std::vector<bool>(5, false));
  EXPECT_TRUE(nearest_nodes({}, {1.0}).empty());
}

TEST(ColumnRecord, AWarmStateOutsideTheColumnOrOfAnImpossibleSizeIsRefused) {
  ColumnResult c = column(false, false);
  c.warm_states = {{3, {1.0f}}};  // the column has 3 points: α index 3 is not one of them
  EXPECT_THROW(decode_column(encode_column(c)), elbow::InputError);
  c.warm_states = {{1, {1.0f, 2.0f}}};
  std::string bytes = encode_column(c);
  const std::int32_t huge = 1 << 30;  // the state's size field, 12 bytes from the end
  std::memcpy(bytes.data() + bytes.size() - 12, &huge, sizeof huge);
  EXPECT_THROW(decode_column(bytes), elbow::InputError);
  const std::int32_t many = 4;  // more states than points: the count field, 20 bytes from the end
  bytes = encode_column(c);
  std::memcpy(bytes.data() + bytes.size() - 20, &many, sizeof many);
  EXPECT_THROW(decode_column(bytes), elbow::InputError);
}

TEST(ColumnRecord, WithoutTheCompanionItsFieldsAreNeitherWrittenNorRead) {
  const ColumnResult c = column(false, false);
  const ColumnResult back = decode_column(encode_column(c));
  for (const PointResult& p : back.points) {
    EXPECT_EQ(p.converged_no_contact, 0);
    EXPECT_EQ(p.force_no_contact_N, 0.0);
  }
  const std::string bytes = encode_column(c);
  EXPECT_THROW(decode_column(bytes.substr(0, bytes.size() - 1)), elbow::InputError);
  EXPECT_THROW(decode_column(bytes + '\0'), elbow::InputError);
}

}  // namespace
