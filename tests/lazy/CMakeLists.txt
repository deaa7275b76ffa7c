# static.lazy_fits (tests/CMakeLists.txt builds this with clang++): a translation unit that
# includes <duet/duet.hpp> must compile none of the eigen-solvers, decompositions and Spectra
# solvers that the fits use, because the fits and their helpers are templates
# (core/detail/lazy.hpp). clang's -ftime-trace writes, beside each object, the templates its
# translation unit instantiated; check.cmake reads both traces. For the file that only includes,
# the trace lists every one, however quick (granularity 0), so what it shows does not depend on
# the machine's load. The control, which calls every fit, shows that the check would see each
# solver; its trace lists those that took at least 1 ms, which a factorisation always does (a
# full trace of it is 270 MB).
cmake_minimum_required(VERSION 3.23)
project(duet_lazy_fits LANGUAGES CXX)
add_subdirectory("${DUET_SOURCE_DIR}" duet)
add_library(duet_lazy_fits OBJECT includes_only.cpp calls_fits.cpp)
target_link_libraries(duet_lazy_fits PRIVATE duet::duet)
target_compile_options(duet_lazy_fits PRIVATE -ftime-trace)
set_source_files_properties(includes_only.cpp PROPERTIES COMPILE_OPTIONS -ftime-trace-granularity=0)
set_source_files_properties(calls_fits.cpp PROPERTIES COMPILE_OPTIONS -ftime-trace-granularity=1000)
