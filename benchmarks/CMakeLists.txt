find_package(benchmark REQUIRED)
add_executable(latnav_benchmarks PlannerBenchmark.cpp)
target_link_libraries(latnav_benchmarks PRIVATE latnav::lattice benchmark::benchmark_main latnav_warnings)
target_compile_definitions(latnav_benchmarks PRIVATE LATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(latnav_costmap_benchmarks CostMapBenchmark.cpp)
target_link_libraries(latnav_costmap_benchmarks PRIVATE latnav::costlayers benchmark::benchmark_main latnav_warnings)
