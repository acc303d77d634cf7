find_package(benchmark REQUIRED CONFIG)
add_executable(bench_cycle bench_cycle.cpp)
target_link_libraries(bench_cycle PRIVATE kinstack::kinstack benchmark::benchmark)
target_compile_definitions(bench_cycle PRIVATE KINSTACK_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf")
