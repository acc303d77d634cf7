# The firmware path: a model compiled in (exported with `kinstack export-model`, so no URDF,
# KDL, urdfdom or file system at run time), linked against kinstack::core alone (Eigen only),
# built without exception handling. Against an installed package:
#   cmake -S examples/firmware -B build-firmware -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-firmware && build-firmware/firmware_loop
# Cross-compiled for a 64-bit ARM board and run under qemu: see README, "Firmware".
cmake_minimum_required(VERSION 3.16...3.31)
project(kinstack_firmware LANGUAGES CXX)

if(NOT TARGET kinstack::core)  # in-tree builds already have the target
  find_package(kinstack CONFIG REQUIRED)
endif()

add_executable(firmware_loop firmware_loop.cpp)
target_link_libraries(firmware_loop PRIVATE kinstack::core)
# The call site needs no exception handling: the controller comes from the noexcept factory and
# every cycle goes through the noexcept update.
target_compile_options(firmware_loop PRIVATE -fno-exceptions)
