# A consumer of the installed kinstack package:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-example && build-example/kinematics_demo   (or: kinematics_demo URDF TIP [BASE])
cmake_minimum_required(VERSION 3.16...3.31)
project(kinstack_examples LANGUAGES CXX)

if(NOT TARGET kinstack::kinstack)  # in-tree builds already have the target
  find_package(kinstack CONFIG REQUIRED)
endif()
# Where the programs find the shipped URDFs when given none: the installed package's, or the
# source tree's in-tree.
if(NOT kinstack_URDF_DIR)
  set(kinstack_URDF_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../urdf)
endif()

file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${example_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE kinstack::kinstack)
  target_compile_definitions(${name} PRIVATE KINSTACK_URDF_DIR="${kinstack_URDF_DIR}")
endforeach()
