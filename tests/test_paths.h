#pragma once
// Where a test finds the source tree, the build tree and the real recorded data (../shared/data).
// Every test executable is compiled with `-include tests/test_paths.h` and links one generated
// file, build/tests/test_paths.cc, that holds the three absolute paths. They used to be -D
// definitions on each test's command line, which made every test object depend on where the
// checkout sits, so ccache could not share them between checkouts (worktrees, CI's clone).
namespace skygvins_test_paths {
const char* SourceDir();      // the repo root
const char* BinaryDir();      // the CMake build directory
const char* SharedDataDir();  // ../shared/data beside the repo (may not exist)
}  // namespace skygvins_test_paths

#define SKYGVINS_SOURCE_DIR (::skygvins_test_paths::SourceDir())
#define SKYGVINS_BINARY_DIR (::skygvins_test_paths::BinaryDir())
#define SKYGVINS_SHARED_DATA_DIR (::skygvins_test_paths::SharedDataDir())
