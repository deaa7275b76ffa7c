# static.lazy_fits (tests/CMakeLists.txt builds this with clang++): a translation unit that
# includes <duet/duet.hpp> must compile none of the eigen-solvers, decompositions and Spectra
# solvers that the fits use, because the fits and their helpers are templates
# (core/detail/lazy.hpp). clang's -ftime-trace writes, beside each object, the templates its
# translation unit instantiated (those that took at least 100 µs); check.cmake reads both
# traces. The control, which calls every fit, shows that the check would see each solver.
cmake_minimum_required(VERSION 3.23)
project(duet_lazy_fits LANGUAGES CXX)
add_subdirectory("${DUET_SOURCE_DIR}" duet)
add_library(duet_lazy_fits OBJECT includes_only.cpp calls_fits.cpp)
target_link_libraries(duet_lazy_fits PRIVATE duet::duet)
target_compile_options(duet_lazy_fits PRIVATE -ftime-trace -ftime-trace-granularity=100)
