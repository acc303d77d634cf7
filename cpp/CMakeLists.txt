include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Four libraries: kinstack::core (Eigen only: model, kinematics, tasks, solver, controller,
# multi-rate scheduler, status codes; what firmware links), kinstack::sim (on core: the
# simulator's base models and closed loop), kinstack::ros2 (on sim: a controller node's cycle on
# serialized ROS 2 messages, CDR read and written in place; no ROS package needed) and
# kinstack::urdf (the URDF loader, RobotModel::fromUrdfFile/fromUrdfString, on urdfdom and KDL).
# kinstack::kinstack is all four. Nothing includes upwards: core nothing of sim or ros2.
file(GLOB_RECURSE KINSTACK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM KINSTACK_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/urdf_loader.cpp)
list(FILTER KINSTACK_CORE_SOURCES EXCLUDE REGEX "/src/(sim|ros2)/")
file(GLOB KINSTACK_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp)
file(GLOB KINSTACK_ROS2_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/ros2/*.cpp)

function(kinstack_library target export_name)
  add_library(kinstack::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    EXPORT_NAME ${export_name}
    # No <target>_EXPORTS define (nothing reads it): the shared and the static build of a source
    # then compile with one command line, which ccache (scripts/test.sh) compiles once.
    DEFINE_SYMBOL "")
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  # Eigen's templates instantiated here stay here: a library loaded before kinstack (KDL exports
  # its own JacobiSVD<MatrixXd>, possibly built with other alignment settings; a ROS node links
  # KDL first) must not interpose them, or a buffer allocated by its copy is freed by ours.
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -fvisibility-inlines-hidden)
    if(BUILD_SHARED_LIBS AND NOT APPLE)
      target_link_options(${target} PRIVATE -Wl,-Bsymbolic-functions)
    endif()
  endif()
  # Honours `#pragma omp simd` (vectorised reductions in the solver's small kernels) without
  # OpenMP's run time: no threads, no extra library.
  # No fused multiply-add contraction: GCC contracts by default wherever the target has FMA
  # (aarch64; x86-64 with -march=haswell), which changes the rounding of the same source from one
  # processor to another. Off, a firmware build on ARM gives the x86-64 build's numbers.
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -fopenmp-simd -ffp-contract=off)
  endif()
endfunction()

add_library(kinstack_core ${KINSTACK_CORE_SOURCES})
kinstack_library(kinstack_core core)
target_include_directories(kinstack_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Eigen is part of the public headers. The standard library's threads: kinstack::Batch's pool.
target_link_libraries(kinstack_core PUBLIC Eigen3::Eigen Threads::Threads)
set(KINSTACK_INSTALL_TARGETS kinstack_core)

add_library(kinstack INTERFACE)
add_library(kinstack::kinstack ALIAS kinstack)
set_target_properties(kinstack PROPERTIES EXPORT_NAME kinstack)
target_link_libraries(kinstack INTERFACE kinstack_core)
if(KINSTACK_WITH_SIM)
  add_library(kinstack_sim ${KINSTACK_SIM_SOURCES})
  kinstack_library(kinstack_sim sim)
  target_link_libraries(kinstack_sim PUBLIC kinstack_core)
  target_link_libraries(kinstack INTERFACE kinstack_sim)
  list(APPEND KINSTACK_INSTALL_TARGETS kinstack_sim)
  add_library(kinstack_ros2 ${KINSTACK_ROS2_SOURCES})
  kinstack_library(kinstack_ros2 ros2)
  target_link_libraries(kinstack_ros2 PUBLIC kinstack_sim)
  target_link_libraries(kinstack INTERFACE kinstack_ros2)
  list(APPEND KINSTACK_INSTALL_TARGETS kinstack_ros2)
endif()
if(KINSTACK_WITH_URDF)
  add_library(kinstack_urdf ${CMAKE_CURRENT_SOURCE_DIR}/src/urdf_loader.cpp)
  kinstack_library(kinstack_urdf urdf)
  # KDL and urdfdom are used only inside the loader, so a consumer of the shared library needs
  # neither of them.
  target_link_libraries(kinstack_urdf PUBLIC kinstack_core)
  target_include_directories(kinstack_urdf PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
  target_link_libraries(kinstack_urdf PRIVATE ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES})
  target_link_libraries(kinstack INTERFACE kinstack_urdf)
  list(APPEND KINSTACK_INSTALL_TARGETS kinstack_urdf)
endif()
list(APPEND KINSTACK_INSTALL_TARGETS kinstack)

if(NOT KINSTACK_BUILD_PYTHON)
  install(TARGETS ${KINSTACK_INSTALL_TARGETS} EXPORT kinstackTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/kinstack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # The shipped robot descriptions, for the examples and for users: kinstack_URDF_DIR.
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/urdf/ DESTINATION ${CMAKE_INSTALL_DATADIR}/kinstack/urdf
          FILES_MATCHING PATTERN "*.urdf")
  set(KINSTACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kinstack)
  install(EXPORT kinstackTargets NAMESPACE kinstack:: DESTINATION ${KINSTACK_CMAKE_DIR})
  get_target_property(_kinstack_type kinstack_core TYPE)
  set(_kinstack_with_urdf ${KINSTACK_WITH_URDF})
  set(KINSTACK_INSTALL_URDF_DIR ${CMAKE_INSTALL_DATADIR}/kinstack/urdf)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/kinstackConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/kinstackConfig.cmake
    INSTALL_DESTINATION ${KINSTACK_CMAKE_DIR}
    PATH_VARS KINSTACK_INSTALL_URDF_DIR)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kinstackConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kinstackConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/kinstackConfigVersion.cmake
    DESTINATION ${KINSTACK_CMAKE_DIR})
endif()
