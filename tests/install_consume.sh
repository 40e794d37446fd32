#!/usr/bin/env bash
# Installs obspace from the build tree into a temporary prefix and builds a project of its own
# against the installed package.
#   install_consume.sh collision BUILD SRC: component collision only; the consumer's configure
#     must not look up LibTorch, Box2D or yaml-cpp, and neither its link line nor `ldd` may name
#     one of their libraries; then it plans.
#   install_consume.sh full BUILD SRC: the whole package from a relocated copy of the prefix (the
#     original removed): `obspace models` must find every shipped model under the copy, `obspace
#     generate --method nn` must work from a folder outside the source tree, and the consumer
#     (nn + a scene) must run.
set -euo pipefail
mode=$1 build=$2 src=$3 work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "install_consume $mode: $*" >&2; exit 1; }
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"

if [[ $mode == collision ]]; then
  cmake -S "$src/tests/cmake_export/collision" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
  for dep in Torch box2d yaml-cpp; do
    if grep -q "^${dep}_DIR:" "$work/build/CMakeCache.txt"; then
      fail "configure looked up $dep"
    fi
  done
  cmake --build "$work/build" -- -v > "$work/build.log" || { cat "$work/build.log"; exit 1; }
  link=$(grep -- "-o consumer" "$work/build.log" || true)
  [[ -n $link ]] || fail "no link line in the build log"
  # Library names only (not the random temporary paths or ldd's load addresses).
  forbidden='(^|[/ ])(lib)?(torch[a-z_]*|c10|box2d|yaml-cpp)\.(so|a)|-l(torch|c10|box2d|yaml-cpp)\b'
  if grep -Eq "$forbidden" <<< "$link"; then fail "link line names a forbidden library: $link"; fi
  libs=$(ldd "$work/build/consumer" | awk '{print $1}')
  if grep -Eq "$forbidden" <<< "$libs"; then fail "ldd names a forbidden library: $libs"; fi
  grep -q "libobspace_collision" <<< "$libs$link" || fail "consumer does not use obspace_collision"
  echo "link line and ldd: no LibTorch, Box2D or yaml-cpp ($(wc -l <<< "$libs") shared libraries)"
  "$work/build/consumer"
elif [[ $mode == full ]]; then
  mv "$work/prefix" "$work/moved"  # relocate: nothing may point to the old prefix
  prefix=$work/moved
  mkdir "$work/run" && cd "$work/run"
  "$prefix/bin/obspace" models --json models.json > /dev/null || { cat models.json; fail "obspace models found not every model"; }
  python3 - "$prefix" models.json <<'PY' || fail "a shipped model was not found under the prefix"
import json, os, sys
prefix, models = os.path.realpath(sys.argv[1]), json.load(open(sys.argv[2]))
for name, path in models["shipped"].items():
    assert path and os.path.realpath(path).startswith(prefix + "/share/obspace/models/"), (name, path)
print("models found under the relocated prefix:", len(models["shipped"]))
PY
  "$prefix/bin/obspace" example --n 150 --seed 4 --out samples.csv
  "$prefix/bin/obspace" generate --method nn --family motion --alpha 0.9 --input samples.csv --json nn.json > /dev/null
  grep -q '"method": "nn"' nn.json || fail "generate --method nn wrote no polygon"
  # The Python package, when it was built: importable from the relocated prefix alone, nn from
  # the installed models.
  if [[ -d "$prefix/lib/python3/dist-packages/obspace" ]]; then
    PYTHONPATH="$prefix/lib/python3/dist-packages" OBSPACE_MODEL_DIR= /usr/bin/python3 - "$prefix" <<'PY' \
      || fail "the installed Python package does not work"
import os, sys
import obspace
prefix = os.path.realpath(sys.argv[1])
assert os.path.realpath(obspace.__file__).startswith(prefix + "/"), obspace.__file__
s = obspace.families.sample("motion", instance_seed=1, n=100, seed=1)
assert obspace.generate(s, 0.9, "ilp").area > 0
nn = obspace.generate(s, 0.9, "nn", family="motion")
shipped = obspace.models()["shipped"]["motion_family.obsnn"]
assert os.path.realpath(shipped).startswith(prefix + "/share/obspace/models/"), shipped
print("python: import obspace from the relocated prefix, nn area %.1f m^2" % nn.area)
PY
  fi
  cmake -S "$src/tests/cmake_export/full" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$prefix" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
  cmake --build "$work/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
  cp "$src/tests/data/scene_small.yaml" scene.yaml
  OBSPACE_MODEL_DIR= "$work/build/consumer" scene.yaml | tee consumer.log
  grep -q "nn model $prefix/share/obspace/models/motion_family.obsnn" consumer.log \
    || fail "the consumer did not take the installed model"
else
  fail "unknown mode (collision or full)"
fi
