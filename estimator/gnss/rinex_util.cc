#include "estimator/gnss/rinex_util.h"

#include <cmath>
#include <cstdint>

namespace skygvins::gnss {

std::string ReadError::ToString() const {
  std::string s = source.empty() ? std::string("<input>") : source;
  if (line > 0) s += ":" + std::to_string(line);
  if (byte_offset >= 0) s += ": byte " + std::to_string(byte_offset);
  if (!field.empty()) s += ": field '" + field + "'";
  s += ": " + message;
  return s;
}

namespace detail {
namespace {
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
double Pow10(int e) {
  if (e >= 0 && e <= 22) return kPow10[e];
  if (e < 0 && e >= -22) return 1.0 / kPow10[-e];
  return std::pow(10.0, e);
}
}  // namespace

NumStatus ParseNumber(std::string_view s, double* out) {
  size_t i = 0, n = s.size();
  while (i < n && s[i] == ' ') ++i;
  while (n > i && s[n - 1] == ' ') --n;
  if (i == n) return NumStatus::kBlank;
  bool neg = false;
  if (s[i] == '-' || s[i] == '+') {
    neg = s[i] == '-';
    ++i;
  }
  uint64_t mant = 0;
  int digits = 0, frac_digits = 0, dropped = 0;
  bool any = false, dot = false;
  for (; i < n; ++i) {
    const char c = s[i];
    if (c >= '0' && c <= '9') {
      any = true;
      if (digits < 18) {
        mant = mant * 10 + static_cast<uint64_t>(c - '0');
        if (mant) ++digits;
        if (dot) ++frac_digits;
      } else if (!dot) {
        ++dropped;
      }
    } else if (c == '.' && !dot) {
      dot = true;
    } else {
      break;
    }
  }
  if (!any) return NumStatus::kBad;
  int exp10 = 0;
  if (i < n) {
    const char c = s[i];
    if (c != 'E' && c != 'e' && c != 'D' && c != 'd') return NumStatus::kBad;
    ++i;
    bool eneg = false;
    if (i < n && (s[i] == '-' || s[i] == '+')) {
      eneg = s[i] == '-';
      ++i;
    }
    if (i == n) return NumStatus::kBad;
    int e = 0;
    for (; i < n; ++i) {
      if (s[i] < '0' || s[i] > '9') return NumStatus::kBad;
      if (e < 10000) e = e * 10 + (s[i] - '0');
    }
    exp10 = eneg ? -e : e;
  }
  const int scale = exp10 - frac_digits + dropped;
  double v = static_cast<double>(mant);
  if (scale < 0 && scale >= -22) v /= kPow10[-scale];
  else if (scale != 0) v *= Pow10(scale);
  if (!std::isfinite(v)) return NumStatus::kBad;
  *out = neg ? -v : v;
  return NumStatus::kOk;
}

bool LineSource::Get(std::string* line) {
  if (pushed_back_) {
    pushed_back_ = false;
    *line = last_;
    ++line_no_;
    return true;
  }
  if (!std::getline(in_, last_)) return false;
  if (!last_.empty() && last_.back() == '\r') last_.pop_back();
  ++line_no_;
  *line = last_;
  return true;
}

void LineSource::Fail(const std::string& field, const std::string& message) const {
  ParseFailure f;
  f.error.source = name_;
  f.error.line = line_no_;
  f.error.field = field;
  f.error.message = message;
  throw f;
}

std::string_view Cols(std::string_view line, size_t col, size_t width) {
  if (col >= line.size()) return {};
  return line.substr(col, width);
}

std::string Trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t')) --b;
  return std::string(s.substr(a, b - a));
}

double Num(const LineSource& src, std::string_view line, size_t col, size_t width, const char* field,
           double blank_value) {
  double v = 0.0;
  const std::string_view f = Cols(line, col, width);
  switch (ParseNumber(f, &v)) {
    case NumStatus::kOk: return v;
    case NumStatus::kBlank: return blank_value;
    case NumStatus::kBad: break;
  }
  src.Fail(field, "not a number: '" + std::string(f) + "' (columns " + std::to_string(col + 1) + "-" +
                      std::to_string(col + width) + ")");
}

double NumRequired(const LineSource& src, std::string_view line, size_t col, size_t width, const char* field) {
  double v = 0.0;
  const std::string_view f = Cols(line, col, width);
  const NumStatus st = ParseNumber(f, &v);
  if (st == NumStatus::kOk) return v;
  src.Fail(field, st == NumStatus::kBlank ? "missing value (columns " + std::to_string(col + 1) + "-" +
                                                std::to_string(col + width) + ")"
                                          : "not a number: '" + std::string(f) + "'");
}

int IntRequired(const LineSource& src, std::string_view line, size_t col, size_t width, const char* field) {
  const double v = NumRequired(src, line, col, width, field);
  if (v != std::floor(v) || std::abs(v) > 1e9) src.Fail(field, "not an integer: '" + std::string(Cols(line, col, width)) + "'");
  return static_cast<int>(v);
}

}  // namespace detail
}  // namespace skygvins::gnss
