find_package(benchmark 1.7 REQUIRED)

add_executable(duet_benchmarks session_bench.cpp filter_bench.cpp phase_bench.cpp)
target_link_libraries(duet_benchmarks PRIVATE duet::duet duet_warnings benchmark::benchmark_main)

# duet's side of benchmarks/peers/reducers.py (the comparison with scikit-learn).
find_package(CLI11 CONFIG REQUIRED)
add_executable(duet_reduce_tool peers/reduce_tool.cpp)
target_link_libraries(duet_reduce_tool PRIVATE duet::duet duet_warnings CLI11::CLI11)

# duet's side of benchmarks/peers/mappers.py (the comparison with scikit-learn and numpy).
# Built with AVX2 and FMA when this machine has them, as numpy's OpenBLAS picks its kernels for
# the machine at run time: without them Eigen stays at SSE2 and the networks' products run at
# half speed. (Not -march=native: GCC 12 warns inside Eigen's AVX-512 kernels.)
add_executable(duet_map_tool peers/map_tool.cpp)
target_link_libraries(duet_map_tool PRIVATE duet::duet duet_warnings CLI11::CLI11)
if(EXISTS /proc/cpuinfo)
  file(READ /proc/cpuinfo duet_cpuinfo)
  if(duet_cpuinfo MATCHES " avx2 " AND duet_cpuinfo MATCHES " fma ")
    target_compile_options(duet_map_tool PRIVATE -mavx2 -mfma)
  endif()
endif()
