#pragma once
// JSON text written straight into one buffer, without a DOM: what the batch front ends (the
// service's solve endpoints, `elbow solve --batch --json`) answer with. Numbers are
// std::to_chars' shortest form, which reads back to the same double; a double with an
// integral value keeps a ".0" so that it stays a float for the reader, as nlohmann's dump
// writes it; a non-finite number is null, as nlohmann writes it.
#include <cstdint>
#include <string>
#include <string_view>

namespace elbow::eq {

// Appends the shortest round-trip text of x (null when not finite) to out.
void append_json_number(std::string& out, double x);
// Appends s as a JSON string: quotes, and \" \\ and control characters escaped.
void append_json_string(std::string& out, std::string_view s);

// Appends to out. While the writer lives, out holds slack beyond what was written (so that
// small pieces cost no reallocation check each); the destructor trims it: use out only after.
class JsonWriter {
 public:
  explicit JsonWriter(std::string& out) : out_(out), size_(out.size()) {}
  ~JsonWriter() { out_.resize(size_); }
  JsonWriter(const JsonWriter&) = delete;
  JsonWriter& operator=(const JsonWriter&) = delete;

  // The key of the next value, inside an object; keys are the program's own, never escaped.
  JsonWriter& key(std::string_view k);
  void number(double x);
  void integer(long long x);
  void boolean(bool b);
  void string(std::string_view s);
  void raw(std::string_view json);  // an already written JSON value
  void begin_object() { open('{'); }
  void end_object() { close('}'); }
  void begin_array() { open('['); }
  void end_array() { close(']'); }

 private:
  void separate();  // the comma before a value or key that is not its container's first
  void open(char c);
  void close(char c);
  char* room(std::size_t n);  // where n more bytes may be written
  void put(char c);
  void put(std::string_view s);

  std::string& out_;
  std::size_t size_;  // what is written; out_.size() beyond it is slack
  std::uint64_t has_items_ = 0;  // bit d: the container at depth d already has an element
  int depth_ = 0;
  bool after_key_ = false;
};

}  // namespace elbow::eq
