#!/usr/bin/env bash
# Runs a command and, if it fails, says so and runs it once more. Used only for the browser test,
# whose same-epoch sky-plot/API comparison is timing-sensitive on a loaded machine (about 1 run
# in 4 found no epoch shown by both with a valid mask and >= 1 NLOS; root cause open, see the issue note).
"$@" && exit 0
echo "retry_once: first attempt failed; running once more" >&2
exec "$@"
