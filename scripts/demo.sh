#!/usr/bin/env bash
# The main job on built-in data (`make demo`). Grows as the product grows.
set -euo pipefail
build="${1:-build}"
"$build"/tools/skygvins/skygvins --help
