# Run by static.lazy_fits after building this folder's project: cmake -DTRACES=<its build
# folder> -P check.cmake. Fails if the translation unit that only includes <duet/duet.hpp>
# instantiated a solver below, or if the control that calls every fit instantiated none of
# one (the check could not see it).
set(solvers
  "Eigen::SelfAdjointEigenSolver<"
  "Eigen::EigenSolver<"
  "Eigen::CompleteOrthogonalDecomposition<"
  "Eigen::LDLT<"
  "Eigen::LLT<Eigen::Matrix<double, -1, -1, 0>, 1>::compute<"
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
  set(event "\"name\":\"InstantiateFunction\",\"args\":{\"detail\":\"${solver}")
  string(FIND "${lazy}" "${event}" in_lazy)
  string(FIND "${control}" "${event}" in_control)
  if(NOT in_lazy EQUAL -1)
    math(EXPR failures "${failures} + 1")
    message(SEND_ERROR "including <duet/duet.hpp> instantiates ${solver}...: a function that "
                       "is not a template names it (declare it template <detail::Lazy = void>, "
                       "see core/detail/lazy.hpp)")
  endif()
  if(in_control EQUAL -1)
    math(EXPR failures "${failures} + 1")
    message(SEND_ERROR "the control calls every fit but instantiates no ${solver}...: "
                       "the check cannot see it")
  endif()
  if(in_lazy EQUAL -1 AND NOT in_control EQUAL -1)
    message(STATUS "${solver}...: only where a fit is called")
  endif()
endforeach()
if(failures GREATER 0)
  message(FATAL_ERROR "${failures} failed")
endif()
