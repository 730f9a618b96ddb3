#!/usr/bin/env bash
# tvsim as its users get it (CI runs this after the test suite):
#  1. install a built tree to a temporary prefix;
#  2. compile a plugin that includes only <tvsim/controller.h> with nothing but the
#     installed include directory and Eigen on its include path, and load it;
#  3. configure, build and test a copy of examples/ (outside the source tree) against the
#     installed package only, and check that nothing of it points into the source tree;
#  4. the Python package from the prefix (PYTHONPATH=<prefix>/lib/python3/dist-packages):
#     it imports, finds the installed scenes and libtvsim, and the example's pytest suite
#     (examples/python) passes against it;
#  5. build the Debian package, install it with apt-get, run the default scene of the
#     installed tvsim from /tmp with the command and with the system python3 (no
#     PYTHONPATH), then remove the package again (TVSIM_SKIP_DEB=1 skips 5).
# TVSIM_BUILD_DIR (default build) must be configured and built.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
build=$(cd "${TVSIM_BUILD_DIR:-build}" && pwd)
jobs=$(nproc 2>/dev/null || echo 2)
work=$(mktemp -d /tmp/tvsim-sdk.XXXXXX)
trap 'rm -rf "$work"' EXIT
unset TVSIM_DATA_DIR
start=$(date +%s)
step() { echo "-- $* ($(( $(date +%s) - start )) s)"; }

step "install to $work/prefix"
targets=(tvsim tvsim_shared)
# The Python package, when this build has it (not in sanitizer builds: docs/python.md).
if ls "$build"/python/tvsim/_core.*.so >/dev/null 2>&1; then python=1; targets+=(tvsim_python); else python=0; fi
cmake --build "$build" -j"$jobs" --target "${targets[@]}" >/dev/null
cmake --install "$build" --prefix "$work/prefix" --strip >/dev/null
prefix="$work/prefix"
test -x "$prefix/bin/tvsim" && test -f "$prefix/include/tvsim/controller.h" && test -f "$prefix/include/tvsim/testing.h"
test -f "$prefix/share/tvsim/scenes/spacecraft_slosh.xml" && test -f "$prefix/lib/cmake/tvsim/tvsimConfig.cmake"

step "a plugin compiled with only the installed headers and Eigen"
flags=(-std=c++20 -fPIC -Wall -Wextra -Wpedantic -Werror -I"$prefix/include" -I/usr/include/eigen3)
c++ "${flags[@]}" -shared "$src/tests/plugin/example_plugin.cc" -o "$work/libdamper.so"
# Every header it read is tvsim's installed API, Eigen, the C++ standard library or libc.
c++ "${flags[@]}" -M "$src/tests/plugin/example_plugin.cc" | tr ' \\' '\n\n' | grep -v -e '^$' -e ':$' |
  grep -Ev "^($prefix/include/tvsim/|/usr/include/eigen3/|/usr/include/c\+\+/|/usr/include/x86_64-linux-gnu/c\+\+/|/usr/lib/gcc/|/usr/include/[a-z_0-9-]+\.h$|/usr/include/x86_64-linux-gnu/(bits|sys|gnu|asm)/|/usr/include/(linux|asm-generic)/)" |
  grep -v "example_plugin.cc" > "$work/other_headers" || true
if [ -s "$work/other_headers" ]; then
  echo "error: the plugin API pulls in other headers:" >&2; cat "$work/other_headers" >&2; exit 1
fi
sed -e "s|\${plugin}|$work/libdamper.so|" "$src/tests/fixtures/scenes/e2e_plugin.xml" > "$work/damper.xml"
(cd /tmp && "$prefix/bin/tvsim" check --load-plugins "$work/damper.xml")

step "the example project against the installed package only"
cp -r "$prefix/share/tvsim/examples" "$work/example"
cmake -S "$work/example" -B "$work/example/build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/example/build" -j"$jobs"
if grep -rlF "$src" "$work/example/build" --include=CMakeCache.txt --include=*.make --include=*.txt --include=*.cmake; then
  echo "error: the example's build refers to the source tree $src" >&2
  exit 1
fi
(cd "$work/example/build" && ctest --output-on-failure -j"$jobs")

if [ "$python" = 1 ]; then
  step "the Python package from the prefix"
  pkg="$prefix/lib/python3/dist-packages"
  test -f "$pkg/tvsim/__init__.py" && ls "$pkg"/tvsim/_core.*.so >/dev/null
  (cd /tmp && PYTHONPATH="$pkg" PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 - "$prefix" <<'PY'
import sys, tvsim
prefix = sys.argv[1]
assert tvsim.__file__.startswith(prefix), tvsim.__file__
assert tvsim.data_dir() == prefix + "/share/tvsim", tvsim.data_dir()
r = tvsim.run(tvsim.scene_path("twolink_spinup.xml"))
assert r.ok and len(r.log["time"]) == 5001, r
print("python:", r, "from", tvsim.__file__)
PY
  )
  (cd "$work/example/python" && PYTHONPATH="$pkg" PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 -m pytest -q -p no:cacheprovider)
fi

if [ "${TVSIM_SKIP_DEB:-0}" = 1 ]; then step "done (no .deb)"; exit 0; fi
step "the Debian package"
rm -f "$build"/tvsim_*.deb
(cd "$build" && cpack -G DEB >/dev/null)
deb=$(ls "$build"/tvsim_*.deb)
dpkg-deb -f "$deb" Package Version Depends
if dpkg-deb -f "$deb" Depends | grep -q mujoco; then
  echo "error: the package depends on MuJoCo, which only MJCF import may use (loaded when needed)" >&2
  exit 1
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
if dpkg-query -W -f='${Status}' tvsim 2>/dev/null | grep -q "install ok installed"; then
  echo "error: a tvsim package is installed already; not replacing it" >&2
  exit 1
fi
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$deb" >/dev/null
trap '$SUDO env DEBIAN_FRONTEND=noninteractive apt-get remove -y -qq tvsim >/dev/null; rm -rf "$work"' EXIT
step "the installed tvsim runs its default scene from /tmp"
(cd /tmp && /usr/bin/tvsim run /usr/share/tvsim/scenes/spacecraft_slosh.xml --out "$work/run" --quiet)
grep -q '"status": "done"' "$work/run/summary.json"
ls "$work/run/frames/main" | head -1 >/dev/null
if [ "$python" = 1 ]; then
  step "the installed package with the system python3, from /tmp"
  test -f /usr/lib/python3/dist-packages/tvsim/__init__.py
  (cd /tmp && env -u PYTHONPATH PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 - "$work/pyrun" <<'PY'
import json, sys, tvsim
assert tvsim.__file__.startswith("/usr/lib/python3/dist-packages/tvsim/"), tvsim.__file__
assert tvsim.data_dir() == "/usr/share/tvsim", tvsim.data_dir()
r = tvsim.run("/usr/share/tvsim/scenes/spacecraft_slosh.xml", out=sys.argv[1])
assert r.ok, r
assert json.load(open(sys.argv[1] + "/summary.json"))["status"] == "done"
print("python:", r, "from", tvsim.__file__)
PY
  )
fi
step "done"
