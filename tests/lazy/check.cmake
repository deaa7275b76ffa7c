# Run by static.lazy_fits after building this folder's project: cmake -DTRACES=<its build
# folder> -P check.cmake. Fails if the translation unit that only includes <duet/duet.hpp>
# instantiated a solver below, or if the control that calls every fit instantiated none of
# one (the check could not see it).
# Each name is looked for anywhere in an instantiated function's name, so that a solver's
# base classes (SimplicialCholeskyBase<SimplicialLDLT<…>>::factorize_preordered) count too.
# Constructors, destructors and size accessors that take no template of their own are let
# through (a last name that is capitalised, or rows or cols): a class that holds a solver, such
# as the Esn's workspace, compiles them wherever it is used, and they do no work. A computing
# constructor is a template (SelfAdjointEigenSolver<…>::SelfAdjointEigenSolver<Matrix>) and
# still counts. The spelling is clang 14's (Debian 12's clang++), as is the trace format.
cmake_policy(VERSION 3.23)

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

# Sets `out` to the functions whose names contain `solver` that `trace` shows instantiated, less
# those let through above. clang writes each event as
# {..., "name":"InstantiateFunction","args":{"detail":"<name>"}}; the solvers' names hold no
# regular-expression metacharacters, so they go into the pattern as they are.
function(instantiated trace solver out)
  set(event "\"name\":\"InstantiateFunction\",\"args\":{\"detail\":\"[^\"]*${solver}[^\"]*")
  string(REGEX MATCHALL "${event}" found "${trace}")
  list(FILTER found EXCLUDE REGEX "::(~?[A-Z][A-Za-z]*|rows|cols)$")
  list(TRANSFORM found REPLACE "^.*\"detail\":\"" "")
  set(${out} "${found}" PARENT_SCOPE)
endfunction()

read_trace(includes_only lazy_trace)
read_trace(calls_fits control_trace)
set(failures 0)
foreach(solver IN LISTS solvers)
  instantiated("${lazy_trace}" "${solver}" in_lazy)
  instantiated("${control_trace}" "${solver}" in_control)
  if(in_lazy)
    math(EXPR failures "${failures} + 1")
    list(GET in_lazy 0 first)
    message(SEND_ERROR "including <duet/duet.hpp> instantiates ${first}: a function that is "
                       "not a template calls it (declare it template <detail::Lazy = void>, "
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
