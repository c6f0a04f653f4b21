#!/usr/bin/env bash
# Prints the Markdown description of this machine that goes with committed benchmark results.
#   bench/machine.sh BUILD_DIR "COMMAND THAT PRODUCED THE RESULTS"
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:?build directory}"
COMMAND="${2:?command}"
echo "# Machine of the committed benchmark run"
echo
echo "- date (UTC): $(date -u '+%Y-%m-%d %H:%M:%S')"
echo "- git commit: $(git -C "$ROOT" rev-parse HEAD 2>/dev/null || echo unknown)"
echo "- command: \`$COMMAND\`"
echo "- load before the run (uptime): $(uptime)"
echo "- OS: $(. /etc/os-release && echo "$PRETTY_NAME"), kernel $(uname -r)"
echo "- compiler: $(g++ --version | head -1); build type: $(grep -m1 CMAKE_BUILD_TYPE "$BUILD/CMakeCache.txt" 2>/dev/null | cut -d= -f2)"
echo "- BLAS/LAPACK: $(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null), $(readlink -f /usr/lib/x86_64-linux-gnu/liblapack.so.3 2>/dev/null) (Eigen does its own dense algebra; BLAS is only used by MUMPS inside Ipopt)"
echo "- Ipopt $(pkg-config --modversion ipopt 2>/dev/null), NLopt $(pkg-config --modversion nlopt 2>/dev/null), Eigen $(pkg-config --modversion eigen3 2>/dev/null)"
echo
echo '```'
echo '$ lscpu'
lscpu
echo
echo '$ free -h'
free -h
echo '```'
