#include "tools/dataset/csv_util.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>

namespace skygvins::dataset {

std::vector<std::string_view> SplitFields(std::string_view line, char sep) {
  std::vector<std::string_view> out;
  auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
  };
  if (sep == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
      if (j > i) out.push_back(line.substr(i, j - i));
      i = j;
    }
    return out;
  }
  size_t start = 0;
  while (true) {
    size_t p = line.find(sep, start);
    out.push_back(trim(line.substr(start, p == std::string_view::npos ? std::string_view::npos : p - start)));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  return out;
}

bool ParseInt64(std::string_view s, int64_t* v) {
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool ParseDouble(std::string_view s, double* v) {
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*v);
}

bool ParseSecondsToNs(std::string_view s, int64_t* ns) {
  bool neg = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    neg = s[0] == '-';
    s.remove_prefix(1);
  }
  const size_t dot = s.find('.');
  std::string_view ip = s.substr(0, dot), fp = dot == std::string_view::npos ? "" : s.substr(dot + 1);
  if (ip.empty() && fp.empty()) return false;
  int64_t sec = 0;
  if (!ip.empty() && !ParseInt64(ip, &sec)) return false;
  if (sec < 0 || sec > 9'000'000'000LL) return false;
  int64_t frac = 0;
  int digits = 0;
  for (char ch : fp) {
    if (ch < '0' || ch > '9') return false;
    if (digits < 9) {
      frac = frac * 10 + (ch - '0');
      ++digits;
    }
  }
  while (digits < 9) {
    frac *= 10;
    ++digits;
  }
  *ns = (sec * 1'000'000'000LL + frac) * (neg ? -1 : 1);
  return true;
}

std::string NsToSecondsText(int64_t ns) {
  const bool neg = ns < 0;
  const uint64_t a = neg ? static_cast<uint64_t>(-ns) : static_cast<uint64_t>(ns);
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%s%llu.%09llu", neg ? "-" : "", static_cast<unsigned long long>(a / 1000000000ULL),
                static_cast<unsigned long long>(a % 1000000000ULL));
  return buf;
}

bool LineReader::Next(std::string* line) {
  while (std::getline(in_, *line)) {
    ++line_no_;
    size_t i = 0;
    while (i < line->size() && ((*line)[i] == ' ' || (*line)[i] == '\t' || (*line)[i] == '\r')) ++i;
    if (i == line->size() || (*line)[i] == '#') continue;
    return true;
  }
  return false;
}

bool ReadCsvRows(std::istream& in, const std::string& source, char sep, const CsvRowFn& row, std::string* error) {
  LineReader lr(in, source);
  std::string line;
  while (lr.Next(&line)) {
    const char s = sep != 0 ? sep : (line.find(',') != std::string::npos ? ',' : ' ');
    const std::string problem = row(SplitFields(line, s));
    if (!problem.empty()) {
      if (error) *error = lr.Where() + ": " + problem;
      return false;
    }
  }
  return true;
}

bool ReadCsvFile(const std::string& path, char sep, const CsvRowFn& row, std::string* error) {
  std::ifstream f(path);
  if (!f) {
    if (error) *error = path + ": cannot open";
    return false;
  }
  return ReadCsvRows(f, path, sep, row, error);
}

std::string CheckColumnCount(const std::vector<std::string_view>& fields, size_t n, const char* names) {
  if (fields.size() == n) return {};
  return "expected " + std::to_string(n) + " columns (" + names + "), got " + std::to_string(fields.size());
}

}  // namespace skygvins::dataset
