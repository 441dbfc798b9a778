#include "equilibrium/json_writer.hpp"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstring>

namespace elbow::eq {

void append_json_number(std::string& out, double x) {
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  assert(ec == std::errc());
  out.append(buf, end);
  for (const char* p = buf; p != end; ++p)
    if (*p == '.' || *p == 'e') return;
  out += ".0";
}

void append_json_string(std::string& out, std::string_view s) {
  static constexpr char kHex[] = "0123456789abcdef";
  out += '"';
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      out += "\\u00";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  out += '"';
}

char* JsonWriter::room(std::size_t n) {
  // A kB of slack at a time: the string's capacity still grows geometrically, and a writer
  // made for one answer zero-fills no more than that.
  if (out_.size() - size_ < n) out_.resize(size_ + n + 1024);
  return out_.data() + size_;
}

void JsonWriter::put(char c) {
  *room(1) = c;
  ++size_;
}

void JsonWriter::put(std::string_view s) {
  std::memcpy(room(s.size()), s.data(), s.size());
  size_ += s.size();
}

void JsonWriter::separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  const std::uint64_t bit = std::uint64_t(1) << depth_;
  if (has_items_ & bit) put(',');
  has_items_ |= bit;
}

JsonWriter& JsonWriter::key(std::string_view k) {
  separate();
  char* p = room(k.size() + 3);
  *p++ = '"';
  std::memcpy(p, k.data(), k.size());
  p += k.size();
  *p++ = '"';
  *p++ = ':';
  size_ = static_cast<std::size_t>(p - out_.data());
  after_key_ = true;
  return *this;
}

void JsonWriter::number(double x) {
  separate();
  if (!std::isfinite(x)) return put("null");
  char* const start = room(40);
  const auto [end, ec] = std::to_chars(start, start + 32, x);
  assert(ec == std::errc());
  size_ = static_cast<std::size_t>(end - out_.data());
  for (const char* p = start; p != end; ++p)
    if (*p == '.' || *p == 'e') return;
  put(".0");
}

void JsonWriter::integer(long long x) {
  separate();
  char* const start = room(24);
  const auto [end, ec] = std::to_chars(start, start + 24, x);
  assert(ec == std::errc());
  size_ = static_cast<std::size_t>(end - out_.data());
}

void JsonWriter::boolean(bool b) {
  separate();
  put(b ? std::string_view("true") : std::string_view("false"));
}

void JsonWriter::string(std::string_view s) {
  separate();
  const bool plain = std::all_of(s.begin(), s.end(), [](char c) {
    return c != '"' && c != '\\' && static_cast<unsigned char>(c) >= 0x20;
  });
  if (!plain) {
    std::string escaped;
    append_json_string(escaped, s);
    return put(escaped);
  }
  char* p = room(s.size() + 2);
  *p++ = '"';
  std::memcpy(p, s.data(), s.size());
  p += s.size();
  *p++ = '"';
  size_ = static_cast<std::size_t>(p - out_.data());
}

void JsonWriter::raw(std::string_view json) {
  separate();
  put(json);
}

void JsonWriter::open(char c) {
  separate();
  put(c);
  ++depth_;
  assert(depth_ < 64);  // answers nest three deep
  has_items_ &= ~(std::uint64_t(1) << depth_);
}

void JsonWriter::close(char c) {
  assert(depth_ > 0);
  --depth_;
  put(c);
}

}  // namespace elbow::eq
