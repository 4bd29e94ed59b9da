#!/usr/bin/env bash
# The layering check (cmake/check_layers.cmake) passes on the tree and fails, naming
# the file and both layers, when a lower layer includes a higher one's header.
set -euo pipefail
root="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake -DSOURCE_DIR="$root" -P "$root/cmake/check_layers.cmake" || { echo "FAIL: the tree breaks its layering"; exit 1; }
cp -r "$root/src" "$root/cmake" "$work/"
echo '#include "sim/simulation.hpp"' >> "$work/src/state/particles.hpp"
set +e
msg=$(cmake -DSOURCE_DIR="$work" -P "$work/cmake/check_layers.cmake" 2>&1)
rc=$?
set -e
[ "$rc" -ne 0 ] || { echo "FAIL: an upward include (state -> sim) passed"; exit 1; }
case "$msg" in *"src/state/particles.hpp"*"'state' may not include from 'sim'"*) ;; *) echo "FAIL: message: $msg"; exit 1;; esac
echo "layers: the tree is layered; an upward include is refused"
