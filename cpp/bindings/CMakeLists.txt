find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

file(GLOB KINSTACK_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core MODULE WITH_SOABI ${KINSTACK_BINDING_SOURCES})
target_link_libraries(_core PRIVATE kinstack::kinstack)
target_compile_definitions(_core PRIVATE KINSTACK_VERSION="${PROJECT_VERSION}")
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(_core PRIVATE -ffp-contract=off)  # as the libraries (cpp/CMakeLists.txt)
endif()
install(TARGETS _core DESTINATION kinstack)

# The robot descriptions travel with the Python package (kinstack.urdf_path()).
file(GLOB KINSTACK_URDFS ${PROJECT_SOURCE_DIR}/urdf/*.urdf)
install(FILES ${KINSTACK_URDFS} DESTINATION kinstack/urdf)
file(GLOB KINSTACK_SCENARIOS ${PROJECT_SOURCE_DIR}/scenarios/*.toml)
install(FILES ${KINSTACK_SCENARIOS} DESTINATION kinstack/scenarios)
