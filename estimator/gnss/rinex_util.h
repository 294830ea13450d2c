#pragma once
// Internal helpers shared by the RINEX readers (not part of the public API).
#include <istream>
#include <string>
#include <string_view>

#include "estimator/gnss/read_error.h"

namespace skygvins::gnss::detail {

// Epoch years a reader accepts: GPS time starts in 1980; beyond 2200 is a corrupted field (and
// int64 ns since 1980 would overflow long before the 2262 limit matters).
inline constexpr int kMinYear = 1980, kMaxYear = 2200;

// Thrown inside readers only; public entry points catch it and return the ReadError.
struct ParseFailure {
  ReadError error;
};

enum class NumStatus { kOk, kBlank, kBad };

// Parses a fixed-width numeric field: blanks around, optional sign, digits, '.', and an exponent
// with 'E', 'e', 'D' or 'd'. All-blank -> kBlank.
NumStatus ParseNumber(std::string_view s, double* out);

// Reads lines, strips CR, counts line numbers, and builds errors that name the source and line.
class LineSource {
 public:
  LineSource(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}
  bool Get(std::string* line);
  long line_no() const { return line_no_; }
  const std::string& name() const { return name_; }
  [[noreturn]] void Fail(const std::string& field, const std::string& message) const;
  // Pushes the last line back (one level) so the next Get returns it again.
  void Unget() { pushed_back_ = true; }

 private:
  std::istream& in_;
  std::string name_;
  long line_no_ = 0;
  std::string last_;
  bool pushed_back_ = false;
};

// Field helpers on a line: columns beyond the end count as blank.
std::string_view Cols(std::string_view line, size_t col, size_t width);
// Number; blank gives `blank_value`; non-numeric text fails naming `field`.
double Num(const LineSource& src, std::string_view line, size_t col, size_t width, const char* field,
           double blank_value);
// Number that must be present.
double NumRequired(const LineSource& src, std::string_view line, size_t col, size_t width, const char* field);
int IntRequired(const LineSource& src, std::string_view line, size_t col, size_t width, const char* field);
std::string Trim(std::string_view s);

}  // namespace skygvins::gnss::detail
