# kinstack: task-priority kinematic control of vehicle-manipulator systems.
#
# Plain CMake builds and installs the C++ library with a CMake package config;
# no Python is needed. scikit-build-core switches KINSTACK_BUILD_PYTHON on and
# builds the extension module kinstack._core instead.
cmake_minimum_required(VERSION 3.16...3.31)

if(DEFINED SKBUILD_PROJECT_VERSION)
  set(_kinstack_version ${SKBUILD_PROJECT_VERSION})
else()
  file(READ "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _pyproject)
  string(REGEX MATCH "version = \"([0-9.]+)\"" _ "${_pyproject}")
  set(_kinstack_version ${CMAKE_MATCH_1})
endif()
project(kinstack VERSION ${_kinstack_version} LANGUAGES CXX)

option(KINSTACK_BUILD_PYTHON "Build the Python extension kinstack._core" OFF)
# Off by default: a user's `cmake --build` builds the libraries alone; scripts/test.sh turns the
# tests on (their build is most of the C++ build's time).
option(KINSTACK_BUILD_TESTS "Build the C++ tests (GoogleTest)" OFF)
option(KINSTACK_BUILD_EXAMPLES "Build the C++ examples in-tree" OFF)
option(KINSTACK_BUILD_BENCHMARKS "Build the C++ benchmarks (Google Benchmark)" OFF)
option(KINSTACK_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# OFF: kinstack::core alone (Eigen only; no urdfdom or KDL needed at all), for firmware and
# cross builds. The tests, the examples that load URDFs and the Python module need it ON.
option(KINSTACK_WITH_URDF "Build kinstack::urdf, the URDF loader (urdfdom, KDL)" ON)
# OFF: no kinstack::sim (the simulator's base models and closed loop, Eigen and core only). The
# tests and the Python module need it ON; a firmware build can leave it out.
option(KINSTACK_WITH_SIM "Build kinstack::sim, the simulator's base models and closed loop" ON)

# The installed C++ library is shared by default; the Python module links it
# statically so that the wheel carries no second shared object.
if(NOT DEFINED BUILD_SHARED_LIBS)
  if(KINSTACK_BUILD_PYTHON)
    set(BUILD_SHARED_LIBS OFF)
  else()
    set(BUILD_SHARED_LIBS ON)
  endif()
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(KINSTACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(Threads REQUIRED)
if(KINSTACK_WITH_URDF)
  find_package(orocos_kdl REQUIRED CONFIG)
  find_package(urdfdom REQUIRED CONFIG)
elseif(KINSTACK_BUILD_PYTHON)
  message(FATAL_ERROR "the Python module needs the URDF loader: KINSTACK_WITH_URDF must be ON")
endif()
if(KINSTACK_BUILD_PYTHON AND NOT KINSTACK_WITH_SIM)
  message(FATAL_ERROR "the Python module needs the simulator: KINSTACK_WITH_SIM must be ON")
endif()

add_subdirectory(cpp)

if(KINSTACK_BUILD_PYTHON)
  add_subdirectory(cpp/bindings)
endif()

# The tests build beside the Python module too (scripts/sanitize.sh builds both in one folder,
# so that the sanitized core compiles once); scikit-build-core switches them off.
if(KINSTACK_BUILD_TESTS AND KINSTACK_WITH_URDF AND KINSTACK_WITH_SIM)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(KINSTACK_BUILD_EXAMPLES AND KINSTACK_WITH_URDF AND KINSTACK_WITH_SIM AND NOT KINSTACK_BUILD_PYTHON)
  add_subdirectory(examples/cpp)
endif()
if(KINSTACK_BUILD_EXAMPLES AND NOT KINSTACK_BUILD_PYTHON)
  add_subdirectory(examples/firmware)
endif()

if(KINSTACK_BUILD_BENCHMARKS AND KINSTACK_WITH_URDF AND NOT KINSTACK_BUILD_PYTHON)
  add_subdirectory(benchmarks)
endif()
