include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

file(GLOB_RECURSE KINSTACK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(kinstack ${KINSTACK_SOURCES})
add_library(kinstack::kinstack ALIAS kinstack)
set_target_properties(kinstack PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME kinstack)
target_compile_features(kinstack PUBLIC cxx_std_17)
target_include_directories(kinstack PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Eigen is part of the public headers; KDL and urdfdom are used only inside the
# library, so a consumer of the shared library needs neither of them.
target_link_libraries(kinstack PUBLIC Eigen3::Eigen)
target_include_directories(kinstack PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
target_link_libraries(kinstack PRIVATE ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES})
target_compile_options(kinstack PRIVATE -Wall -Wextra -Wpedantic)
# Honours `#pragma omp simd` (vectorised reductions in the solver's small kernels) without
# OpenMP's run time: no threads, no extra library.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(kinstack PRIVATE -fopenmp-simd)
endif()

if(NOT KINSTACK_BUILD_PYTHON)
  install(TARGETS kinstack EXPORT kinstackTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/kinstack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # The shipped robot descriptions, for the examples and for users: kinstack_URDF_DIR.
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/urdf/ DESTINATION ${CMAKE_INSTALL_DATADIR}/kinstack/urdf
          FILES_MATCHING PATTERN "*.urdf")
  set(KINSTACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kinstack)
  install(EXPORT kinstackTargets NAMESPACE kinstack:: DESTINATION ${KINSTACK_CMAKE_DIR})
  get_target_property(_kinstack_type kinstack TYPE)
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
