#!/usr/bin/env bash
# obspace as a subproject: a parent project add_subdirectory()s the source tree with only the
# core and collision libraries, keeps its own build type and output folders, and links
# obspace::collision. Usage: subproject.sh SRC
set -euo pipefail
src=$1 work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/parent"
cp "$src/tests/cmake_export/collision/main.cpp" "$work/parent/main.cpp"
cat > "$work/parent/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(parent LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY \${PROJECT_BINARY_DIR}/parent-bin)
set(OBSPACE_BUILD_LEARNED OFF CACHE BOOL "")
set(OBSPACE_BUILD_SCENARIOS OFF CACHE BOOL "")
set(OBSPACE_BUILD_EXPERIMENTS OFF CACHE BOOL "")
add_subdirectory("$src" obspace)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE obspace::collision)
CMAKE
cmake -S "$work/parent" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Debug > "$work/configure.log" \
  || { cat "$work/configure.log"; exit 1; }
grep -q "^CMAKE_BUILD_TYPE:STRING=Debug$" "$work/build/CMakeCache.txt" || { echo "build type forced"; exit 1; }
for dep in Torch box2d yaml-cpp CLI11; do
  if grep -q "^${dep}_DIR:" "$work/build/CMakeCache.txt"; then echo "looked up $dep"; exit 1; fi
done
cmake --build "$work/build" --target consumer > "$work/build.log" || { cat "$work/build.log"; exit 1; }
[[ -x $work/build/parent-bin/consumer ]] || { echo "parent's output folder not kept"; exit 1; }
[[ ! -e $work/build/bin ]] || { echo "obspace forced its own output folder"; exit 1; }
"$work/build/parent-bin/consumer"
