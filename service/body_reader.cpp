#include "service/body_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>

namespace elbow::service {
namespace {

using nlohmann::json;

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// A cursor over the body; every read checks the end, so no input can run it past the buffer.
class Cursor {
 public:
  explicit Cursor(std::string_view s) : p_(s.data()), end_(s.data() + s.size()) {}

  void skip_space() {
    while (p_ != end_ && (*p_ == ' ' || *p_ == '\n' || *p_ == '\r' || *p_ == '\t')) ++p_;
  }
  bool at_end() const { return p_ == end_; }
  bool peek(char c) const { return p_ != end_ && *p_ == c; }
  bool take(char c) {
    if (!peek(c)) return false;
    ++p_;
    return true;
  }
  bool take_word(std::string_view w) {
    if (static_cast<std::size_t>(end_ - p_) < w.size() || std::string_view(p_, w.size()) != w) return false;
    p_ += w.size();
    return true;
  }

  // A string of printable ASCII without escapes (the keys, and the values of method etc.):
  // anything else is the DOM path's, which checks UTF-8 and decodes escapes.
  bool read_plain_string(std::string_view& out) {
    if (!take('"')) return false;
    const char* start = p_;
    for (; p_ != end_; ++p_) {
      const auto u = static_cast<unsigned char>(*p_);
      if (*p_ == '"') {
        out = std::string_view(start, static_cast<std::size_t>(p_ - start));
        ++p_;
        return true;
      }
      if (*p_ == '\\' || u < 0x20 || u >= 0x80) return false;
    }
    return false;
  }

  // A number by JSON's grammar, as nlohmann types it: an integer without fraction or
  // exponent (unsigned when not negative), a double otherwise.
  bool read_number(json& out) {
    const char* start = p_;
    take('-');
    if (take('0')) {
    } else if (p_ != end_ && is_digit(*p_) ) {
      while (p_ != end_ && is_digit(*p_)) ++p_;
    } else {
      return false;
    }
    bool integral = true;
    if (take('.')) {
      integral = false;
      if (!digits()) return false;
    }
    if (take('e') || take('E')) {
      integral = false;
      if (!take('+')) take('-');
      if (!digits()) return false;
    }
    return integral ? convert_integer(start, out) : convert_double(start, out);
  }

  bool read_scalar(json& out) {
    if (peek('"')) {
      std::string_view s;
      if (!read_plain_string(s)) return false;
      out = std::string(s);
      return true;
    }
    if (take_word("true")) return out = true, true;
    if (take_word("false")) return out = false, true;
    return read_number(out);
  }

 private:
  bool digits() {
    const char* start = p_;
    while (p_ != end_ && is_digit(*p_)) ++p_;
    return p_ != start;
  }
  bool convert_integer(const char* start, json& out) {
    if (*start == '-') {
      std::int64_t x = 0;
      const auto r = std::from_chars(start, p_, x);
      if (r.ec != std::errc() || r.ptr != p_) return false;  // beyond int64: nlohmann makes it a double
      out = x;
    } else {
      std::uint64_t x = 0;
      const auto r = std::from_chars(start, p_, x);
      if (r.ec != std::errc() || r.ptr != p_) return false;
      out = x;
    }
    return true;
  }
  bool convert_double(const char* start, json& out) {
    double x = 0.0;
    const auto r = std::from_chars(start, p_, x);
    if (r.ec != std::errc() || r.ptr != p_) return false;  // overflow or underflow: the DOM path decides
    out = x;
    return true;
  }

  const char* p_;
  const char* end_;
};

// One flat object into fields (cleared first); false on anything but scalar members.
bool read_object(Cursor& c, std::vector<FlatField>& fields) {
  fields.clear();
  if (!c.take('{')) return false;
  c.skip_space();
  if (c.take('}')) return true;
  do {
    c.skip_space();
    FlatField f;
    if (!c.read_plain_string(f.key)) return false;
    c.skip_space();
    if (!c.take(':')) return false;
    c.skip_space();
    if (!c.read_scalar(f.value)) return false;
    fields.push_back(std::move(f));
    c.skip_space();
  } while (c.take(','));
  return c.take('}');
}

}  // namespace

std::optional<std::vector<SolveQuery>> read_flat_body(eq::Scenario scenario, std::string_view body, bool* was_array) {
  Cursor c(body);
  std::vector<FlatField> fields;
  std::vector<SolveQuery> out;
  auto one = [&]() {
    if (!read_object(c, fields)) return false;
    std::optional<SolveQuery> q = assemble_flat(scenario, fields.data(), fields.size());
    if (!q) return false;
    out.push_back(std::move(*q));
    return true;
  };
  c.skip_space();
  const bool array = c.take('[');
  if (array) {
    // About 50 bytes per query in a compact body: one allocation for the usual batch (capped:
    // a body of blanks must not reserve gigabytes).
    out.reserve(std::min<std::size_t>(body.size() / 48 + 1, 1u << 18));
    do {
      c.skip_space();
      if (!one()) return std::nullopt;  // an empty array too: the DOM path's message
      c.skip_space();
    } while (c.take(','));
    if (!c.take(']')) return std::nullopt;
  } else if (!one()) {
    return std::nullopt;
  }
  c.skip_space();
  if (!c.at_end()) return std::nullopt;
  *was_array = array;
  return out;
}

}  // namespace elbow::service
