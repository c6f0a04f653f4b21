#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, then configures, builds and runs the consumers:
# one linking the umbrella sddt::sddt, one linking sddt::core alone. Fails when the exported link
# interfaces name anything but sddt's own targets and Eigen (each would need a find_dependency in
# sddtConfig.cmake), or when the core-only program's link closure holds a solver, CGAL's GMP/MPFR
# or OpenCV: a controller links sddt::core without them.
set -euo pipefail
build_dir=$1
python=${2:-}  # with the Python package: the interpreter it is built for
source_dir=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$source_dir" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log"
export LD_LIBRARY_PATH="$work/prefix/lib:${LD_LIBRARY_PATH:-}"
"$work/build/consumer"
"$work/build/consumer_core"

# The installed program reads an image through the codecs module installed beside the libraries
# (libsddt_codecs.so, loaded on first use): a black disc on white, as an ASCII PGM.
awk 'BEGIN { print "P2"; print "80 80"; print "255"
             for (y = 0; y < 80; ++y) { row = ""
               for (x = 0; x < 80; ++x) row = row ((x - 40) ^ 2 + (y - 40) ^ 2 < 900 ? " 0" : " 255")
               print row } }' > "$work/disc.pgm"
# Without LD_LIBRARY_PATH: the installed programs find sddt's libraries through their relative
# RUNPATH, and the prefix may be moved (here after installing).
mv "$work/prefix" "$work/moved"
env -u LD_LIBRARY_PATH "$work/moved/bin/sddt" validate "$work/disc.pgm" --json > "$work/disc.json"
grep -q '"admissible": true' "$work/disc.json" || { echo "FAIL: the installed sddt cannot read an image"; cat "$work/disc.json"; exit 1; }
echo "installed sddt reads images through its codecs module ok"
# sddt runs its figure, arm and dataset subcommands in the helper programs installed beside it.
for sub in plot execute bench; do
  env -u LD_LIBRARY_PATH "$work/moved/bin/sddt" "$sub" --help > "$work/help.txt" 2>&1 ||
    { echo "FAIL: the installed sddt $sub --help"; cat "$work/help.txt"; exit 1; }
  grep -q "^Usage: sddt $sub " "$work/help.txt" || { echo "FAIL: sddt $sub --help printed"; cat "$work/help.txt"; exit 1; }
done
for program in sddt sddt-viz sddt-robot sddt-bench; do
  libraries=$(env -u LD_LIBRARY_PATH ldd "$work/moved/bin/$program")
  if echo "$libraries" | grep -E 'not found'; then
    echo "FAIL: the installed $program does not find its libraries"
    exit 1
  fi
done
echo "installed programs run from a moved prefix without LD_LIBRARY_PATH ok"
mv "$work/moved" "$work/prefix"

# The Python package imports from the installed prefix, without LD_LIBRARY_PATH: the module finds
# the libraries through its relative RPATH.
if [[ -n "$python" ]]; then
  package=$(find "$work/prefix" -type d -path '*-packages/sddt' | head -1)
  [[ -n "$package" ]] || { echo "FAIL: the Python package was not installed"; exit 1; }
  env -u LD_LIBRARY_PATH PYTHONPATH="$(dirname "$package")" "$python" -c "
import numpy, sddt
assert sddt.__file__.startswith('$work/prefix'), sddt.__file__
v = sddt.Policy(sddt.Model.identity(1.0)).velocity(numpy.array([[2.0, 1.0, 0.0]]))
assert numpy.allclose(v, [[-6.0, -1.0, 2.0]]), v
print('installed Python package ok:', sddt.__file__)"
fi

# Exported link interfaces: only sddt:: targets and Eigen3::Eigen (found by sddtConfig.cmake).
interfaces=$(awk '/set_target_properties\(/ { name = $0; sub(/.*set_target_properties\(/, "", name); sub(/ .*/, "", name) }
                  /INTERFACE_LINK_LIBRARIES/ { value = $0; sub(/.*INTERFACE_LINK_LIBRARIES "/, "", value)
                                               sub(/"[^"]*$/, "", value); print name ": " value }' \
             "$work/prefix"/lib*/cmake/sddt/sddtTargets.cmake)
echo "exported link interfaces:"
echo "$interfaces" | sed 's/^/  /'
leaks=$(echo "$interfaces" | sed 's/^[^ ]* //' | tr ';' '\n' | grep -v -E '^(sddt::[a-z_]+|Eigen3::Eigen)$' || true)
if [[ -n "$leaks" ]]; then
  echo "FAIL: exported link interfaces name dependencies sddtConfig.cmake does not find:" $leaks
  exit 1
fi

closure=$(ldd "$work/build/consumer_core")
echo "link closure of the sddt::core-only consumer:"
echo "$closure" | sed 's/^\s*/  /'
if echo "$closure" | grep -E 'not found'; then
  echo "FAIL: unresolved libraries"
  exit 1
fi
forbidden=$(echo "$closure" | grep -o -E 'lib(ipopt|nlopt|gmp|mpfr|opencv|CGAL|coinmumps|orocos|kdl_parser|urdf)[^ ]*' || true)
if [[ -n "$forbidden" ]]; then
  echo "FAIL: sddt::core drags in" $forbidden
  exit 1
fi
if ! echo "$closure" | grep -q 'libsddt_core' || echo "$closure" | grep -q -E 'libsddt_(geometry|fit|viz|robot)'; then
  echo "FAIL: the core-only consumer should link libsddt_core and no other room"
  exit 1
fi
echo "core-only closure ok: no Ipopt, NLopt, CGAL/GMP/MPFR, OpenCV"
