# Every dependency comes from Debian's packages. A missing one stops the configure step with one line
# naming the package to install (tools/setup.sh installs them all).

function(handarm_missing what package)
  message(FATAL_ERROR "handarm: ${what} not found: apt-get install ${package}")
endfunction()

find_package(Eigen3 3.3 QUIET NO_MODULE)
if(NOT TARGET Eigen3::Eigen)
  handarm_missing("Eigen3" "libeigen3-dev")
endif()

find_package(urdfdom QUIET)
if(NOT urdfdom_FOUND AND NOT TARGET urdfdom::urdfdom_model)
  handarm_missing("urdfdom" "liburdfdom-dev")
endif()
find_package(console_bridge QUIET)
if(NOT console_bridge_FOUND)
  handarm_missing("console_bridge" "libconsole-bridge-dev")
endif()

find_package(yaml-cpp QUIET)
if(NOT yaml-cpp_FOUND)
  handarm_missing("yaml-cpp" "libyaml-cpp-dev")
endif()

# run.json (handarm-run) and the tests that read it and handarm-kin's JSON.
find_package(nlohmann_json QUIET)
if(NOT nlohmann_json_FOUND)
  handarm_missing("nlohmann_json" "nlohmann-json3-dev")
endif()

find_package(CLI11 QUIET)
if(NOT CLI11_FOUND)
  handarm_missing("CLI11" "libcli11-dev")
endif()

find_package(PkgConfig QUIET)
if(NOT PKG_CONFIG_FOUND)
  handarm_missing("pkg-config" "pkg-config")
endif()
pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)  # handarm-run --view's loopback server
if(NOT HTTPLIB_FOUND)
  handarm_missing("cpp-httplib (pkg-config cpp-httplib)" "libcpp-httplib-dev")
endif()
pkg_check_modules(ODE QUIET IMPORTED_TARGET ode)
if(NOT ODE_FOUND)
  handarm_missing("ODE (pkg-config ode)" "libode-dev")
endif()
# The plants' collision meshes (STL, DAE, OBJ).
pkg_check_modules(ASSIMP QUIET IMPORTED_TARGET assimp)
if(NOT ASSIMP_FOUND)
  handarm_missing("assimp (pkg-config assimp)" "libassimp-dev")
endif()

# Debian ships no CMake config for LCM, and `pkg-config lcm` needs glib's .pc files: find it by hand.
find_library(LCM_LIBRARY NAMES lcm)
find_path(LCM_INCLUDE_DIR NAMES lcm/lcm-cpp.hpp)
if(NOT LCM_LIBRARY OR NOT LCM_INCLUDE_DIR)
  handarm_missing("LCM" "liblcm-dev")
endif()
# The MACs of a run's messages and the config's SHA-256 (libsodium: a library, not the package's own crypto).
find_library(SODIUM_LIBRARY NAMES sodium)
find_path(SODIUM_INCLUDE_DIR NAMES sodium.h)
if(NOT SODIUM_LIBRARY OR NOT SODIUM_INCLUDE_DIR)
  handarm_missing("libsodium" "libsodium-dev")
endif()
find_program(LCM_GEN lcm-gen)
if(NOT LCM_GEN)
  handarm_missing("lcm-gen" "liblcm-bin")
endif()

if(HANDARM_BUILD_TESTS)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    handarm_missing("GoogleTest" "libgtest-dev")
  endif()
endif()

if(HANDARM_BUILD_TESTS OR HANDARM_BUILD_BENCHMARKS)
  find_package(orocos_kdl QUIET)
  if(NOT orocos_kdl_FOUND)
    handarm_missing("orocos_kdl (reference for tests and benchmarks)" "liborocos-kdl-dev")
  endif()
endif()

if(HANDARM_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    handarm_missing("Google Benchmark" "libbenchmark-dev")
  endif()
endif()
