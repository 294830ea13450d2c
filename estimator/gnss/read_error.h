#pragma once
// Error reported by every reader: where (source name and 1-based line, or byte offset for
// binary input), which field, and what was wrong.
#include <string>

namespace skygvins::gnss {

struct ReadError {
  std::string source;   // file name as given by the caller ("<memory>" if none)
  long line = 0;        // 1-based line number (0 when not line-based)
  long byte_offset = -1;// byte offset for binary formats (-1 when not used)
  std::string field;    // e.g. "APPROX POSITION XYZ", "epoch.second", "C1C", "sqrt_a"
  std::string message;

  // "file.rnx:57: field 'C1C': not a number: '12a45.000'"
  std::string ToString() const;
};

}  // namespace skygvins::gnss
