find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# Shared location of the robot descriptions for the tests.
set(KINSTACK_TEST_DEFS KINSTACK_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf")
if(KINSTACK_SANITIZE)
  list(APPEND KINSTACK_TEST_DEFS KINSTACK_UNDER_SANITIZER)
endif()

function(kinstack_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE kinstack::kinstack GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(${name} PRIVATE ${orocos_kdl_LIBRARIES})
  target_compile_definitions(${name} PRIVATE ${KINSTACK_TEST_DEFS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

kinstack_add_test(test_kinematics kinematics.cpp)
kinstack_add_test(test_model_errors model_errors.cpp)
kinstack_add_test(test_solver solver.cpp)
kinstack_add_test(test_task_jacobians task_jacobians.cpp)
kinstack_add_test(test_long_run long_run.cpp)
kinstack_add_test(test_sim_models sim_models.cpp)
kinstack_add_test(test_ros2_cdr ros2_cdr.cpp)
kinstack_add_test(test_batch batch.cpp)

# The C interface from a C99 program (kinstack_c.h must be valid C; nothing may unwind into C).
enable_language(C)
add_executable(test_c_api_program c_api_program.c)
set_target_properties(test_c_api_program PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                                    LINKER_LANGUAGE CXX)
target_compile_options(test_c_api_program PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(test_c_api_program PRIVATE kinstack::core m)
add_test(NAME CApi.ProgramInC COMMAND test_c_api_program)

# Counting allocations replaces malloc; the sanitizers replace it too.
if(NOT KINSTACK_SANITIZE)
  kinstack_add_test(test_no_allocation no_allocation.cpp)
endif()

# The installed package: install into a temporary prefix, build examples/cpp
# against it with find_package(kinstack), run the program.
if(NOT KINSTACK_SANITIZE)
  add_test(NAME installed_package_example
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed_example
      -DGENERATOR=${CMAKE_GENERATOR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/installed_example.cmake)
  # Label slow: it builds a project of its own (scripts/test.sh --quick leaves it out).
  set_tests_properties(installed_package_example PROPERTIES TIMEOUT 600 LABELS slow)
endif()

# Model export: a build step exports every robot of urdf/ as C++ headers, which the test compiles
# in and compares against the URDF-loaded models.
add_executable(export_models_tool export_models_tool.cpp)
target_link_libraries(export_models_tool PRIVATE kinstack::kinstack)
set(KINSTACK_EXPORTED_DIR ${CMAKE_CURRENT_BINARY_DIR}/exported_models)
file(GLOB KINSTACK_TEST_URDFS ${PROJECT_SOURCE_DIR}/urdf/*.urdf)
add_custom_command(OUTPUT ${KINSTACK_EXPORTED_DIR}/exported_models.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${KINSTACK_EXPORTED_DIR}
  COMMAND export_models_tool ${PROJECT_SOURCE_DIR}/urdf ${KINSTACK_EXPORTED_DIR}
  DEPENDS export_models_tool ${KINSTACK_TEST_URDFS} ${CMAKE_CURRENT_SOURCE_DIR}/export_cases.hpp
  COMMENT "Exporting the robots of urdf/ as C++ models")
kinstack_add_test(test_model_export model_export.cpp ${KINSTACK_EXPORTED_DIR}/exported_models.hpp)
target_include_directories(test_model_export PRIVATE ${KINSTACK_EXPORTED_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
