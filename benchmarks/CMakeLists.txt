find_package(benchmark 1.7 REQUIRED)

add_executable(duet_benchmarks session_bench.cpp)
target_link_libraries(duet_benchmarks PRIVATE duet::duet duet_warnings benchmark::benchmark_main)
