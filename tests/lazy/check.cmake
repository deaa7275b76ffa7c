# Run by static.lazy_fits after building this folder's project: cmake -DTRACES=<its build
# folder> -P check.cmake. Fails if the translation unit that only includes <duet/duet.hpp>
# instantiated a solver below, or if the control that calls every fit instantiated none of
# one (the check could not see it).
# Each name is looked for anywhere in an instantiated function's name, so that a solver's
# base classes (SimplicialCholeskyBase<SimplicialLDLT<…>>::factorize_preordered) count too.
# clang's trace lists only instantiations that took at least -ftime-trace-granularity (100 µs,
# tests/lazy/CMakeLists.txt): a solver's factorisation always does, a trivial accessor may not.
set(solvers
  "Eigen::SelfAdjointEigenSolver<"
  "Eigen::EigenSolver<"
  "Eigen::CompleteOrthogonalDecomposition<"
  "Eigen::LDLT<"
  "Eigen::LLT<"
  "Eigen::SimplicialLDLT<"
  "Spectra::")

function(read_trace name out)
  file(GLOB_RECURSE found "${TRACES}/*/${name}.cpp.json")
  list(LENGTH found count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "expected one trace ${name}.cpp.json under ${TRACES}, found ${count}")
  endif()
  file(READ "${found}" text)
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

read_trace(includes_only lazy)
read_trace(calls_fits control)
set(failures 0)
foreach(solver IN LISTS solvers)
  # clang writes each event as {..., "name":"InstantiateFunction","args":{"detail":"<name>"}}.
  # The names hold no regular-expression metacharacters, so they go into the pattern as they are.
  set(event "\"name\":\"InstantiateFunction\",\"args\":{\"detail\":\"[^\"]*${solver}")
  string(REGEX MATCH "${event}" in_lazy "${lazy}")
  string(REGEX MATCH "${event}" in_control "${control}")
  if(in_lazy)
    math(EXPR failures "${failures} + 1")
    message(SEND_ERROR "including <duet/duet.hpp> instantiates ${solver}...: a function that "
                       "is not a template calls it (declare it template <detail::Lazy = void>, "
                       "see core/detail/lazy.hpp)")
  endif()
  if(NOT in_control)
    math(EXPR failures "${failures} + 1")
    message(SEND_ERROR "the control calls every fit but instantiates no ${solver}...: "
                       "the check cannot see it")
  endif()
  if(NOT in_lazy AND in_control)
    message(STATUS "${solver}...: only where a fit is called")
  endif()
endforeach()
if(failures GREATER 0)
  message(FATAL_ERROR "${failures} failed")
endif()
