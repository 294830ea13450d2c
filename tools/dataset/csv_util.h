#pragma once
// Small strict CSV helpers shared by the dataset readers: every failure names source:line and column.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace skygvins::dataset {

// Splits on `sep` (',' or whitespace when sep == ' '); trims blanks around fields.
std::vector<std::string_view> SplitFields(std::string_view line, char sep);
bool ParseInt64(std::string_view s, int64_t* v);
bool ParseDouble(std::string_view s, double* v);  // finite values only
// "1234.000000500" -> 1234000000500 ns exactly (no floating point), also "1234" and "-1.5".
bool ParseSecondsToNs(std::string_view s, int64_t* ns);
std::string NsToSecondsText(int64_t ns);  // inverse: "%lld.%09lld"

// Line-oriented reader: skips blank lines and lines starting with '#'.
class LineReader {
 public:
  LineReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}
  bool Next(std::string* line);  // false at EOF
  int line_no() const { return line_no_; }
  std::string Where() const { return source_ + ":" + std::to_string(line_no_); }

 private:
  std::istream& in_;
  std::string source_;
  int line_no_ = 0;
};

// Reads every data row of a CSV stream (LineReader rules), split with SplitFields on `sep`, or with
// sep == 0 on ',' when the line has one and on whitespace otherwise (TUM). `row` returns an empty
// string to go on, or what is wrong with the row ("column u: not a finite number"); the first problem
// ends the reading and is returned in `error` as "source:line: problem". Every dataset reader uses it.
using CsvRowFn = std::function<std::string(const std::vector<std::string_view>& fields)>;
bool ReadCsvRows(std::istream& in, const std::string& source, char sep, const CsvRowFn& row, std::string* error);
// ReadCsvRows on a file; "path: cannot open" when it cannot be read.
bool ReadCsvFile(const std::string& path, char sep, const CsvRowFn& row, std::string* error);
// "" when `fields` has `n` columns, else "expected n columns (names), got m".
std::string CheckColumnCount(const std::vector<std::string_view>& fields, size_t n, const char* names);

}  // namespace skygvins::dataset
