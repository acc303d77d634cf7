# ctest script: install the library into a fresh prefix, configure and build
# examples/cpp as an outside project with find_package(kinstack CONFIG), and
# run its programs. Fails on the first step that fails.
file(REMOVE_RECURSE ${WORK_DIR})
set(PREFIX ${WORK_DIR}/prefix)

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("$ ${ARGN}\n${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (exit ${rc}): ${ARGN}")
  endif()
  set(LAST_OUTPUT "${out}" PARENT_SCOPE)
endfunction()

step(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX})
if(NOT EXISTS ${PREFIX}/include/kinstack/kinstack.hpp)
  message(FATAL_ERROR "headers were not installed")
endif()
step(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/cpp -B ${WORK_DIR}/build -G ${GENERATOR}
     -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Release)
step(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
step(${WORK_DIR}/build/kinematics_demo ${SOURCE_DIR}/urdf/girona500_arm.urdf ee)
if(NOT LAST_OUTPUT MATCHES "T_world_tip")
  message(FATAL_ERROR "kinematics_demo printed no pose")
endif()
step(${WORK_DIR}/build/auv_control_loop ${SOURCE_DIR}/urdf/girona500_arm.urdf)
if(NOT LAST_OUTPUT MATCHES "final position error")
  message(FATAL_ERROR "auv_control_loop printed no final error")
endif()
step(${WORK_DIR}/build/multirate_loop ${SOURCE_DIR}/urdf/girona500_arm.urdf)
if(NOT LAST_OUTPUT MATCHES "arm-only updates: 5700")
  message(FATAL_ERROR "multirate_loop did not run its updates at their rates")
endif()
