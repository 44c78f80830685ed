#!/bin/sh
# The installed tree works for a consumer: installs BUILD_DIR into a fresh prefix under it, checks what
# is (and is not) there, then configures, builds and runs examples/ against it with find_package(handarm).
#   tools/check_install.sh SOURCE_DIR BUILD_DIR CMAKE_GENERATOR CXX_COMPILER [CONSUMER_CXX_FLAGS]
set -eu
source_dir=$1
build_dir=$2
prefix=$build_dir/install-test
example_build=$build_dir/example-build
rm -rf "$prefix" "$example_build"
cmake --install "$build_dir" --prefix "$prefix" > /dev/null
for file in bin/handarm-kin bin/handarm-run bin/handarm-logger bin/handarm-plant bin/handarm-ik bin/handarm-supervisor \
            include/handarm/model/model.hpp include/handarm/ik/solver.hpp include/handarm/io/csv.hpp \
            include/handarm/config/robot_config.hpp lib/cmake/handarm/handarmConfig.cmake \
            lib/cmake/handarm/handarmConfigVersion.cmake; do
  [ -e "$prefix/$file" ] || { echo "not installed: $file"; exit 1; }
done
if [ -n "${HANDARM_EXPECT_JAR:-}" ] && [ ! -e "$prefix/share/java/handarm_lcmtypes.jar" ]; then
  echo "not installed: share/java/handarm_lcmtypes.jar"
  exit 1
fi
for internal in handarm/sim handarm/node handarm/runtime handarm/transport handarm/launch handarm/config/scenario.hpp \
                handarm/config/yaml_reader.hpp; do
  [ ! -e "$prefix/include/$internal" ] || { echo "internal header installed: include/$internal"; exit 1; }
done
"$prefix/bin/handarm-kin" --help > /dev/null
cmake -S "$source_dir/examples" -B "$example_build" -G "$3" -DCMAKE_CXX_COMPILER="$4" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_CXX_FLAGS="${5:-}" > "$build_dir/example-configure.log" || { cat "$build_dir/example-configure.log"; exit 1; }
cmake --build "$example_build"
output=$("$example_build/solve_puma" "$source_dir/configs/robots/puma560.urdf")
echo "$output"
echo "$output" | grep -q '^6 joints: converged after [0-9]* iterations, position error ' || { echo "unexpected output"; exit 1; }
echo "install ok: $prefix"
