find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real recordings live (see DESIGN.md, "Reference data").
set(DUET_DATA_DEFAULT "${PROJECT_SOURCE_DIR}/../shared/data")

# Compile-only concept tests: a failed build is a failed test.
add_library(duet_static_tests OBJECT static/concepts_test.cpp)
target_link_libraries(duet_static_tests PRIVATE duet::duet duet_warnings)
add_test(NAME static.concepts
  COMMAND "${CMAKE_COMMAND}" --build "${PROJECT_BINARY_DIR}" --target duet_static_tests)

# Including <duet/duet.hpp> compiles none of the fits' solvers (core/detail/lazy.hpp): a
# clang++ build of tests/lazy, whose -ftime-trace files list what each file instantiated.
find_program(DUET_CLANGXX NAMES clang++ clang++-14)
if(DUET_CLANGXX)
  add_test(NAME static.lazy_fits
    COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test
      "${CMAKE_CURRENT_SOURCE_DIR}/lazy" "${CMAKE_CURRENT_BINARY_DIR}/lazy"
      --build-generator "${CMAKE_GENERATOR}"
      --build-options "-DDUET_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                      "-DCMAKE_CXX_COMPILER=${DUET_CLANGXX}"
      --test-command "${CMAKE_COMMAND}" "-DTRACES=${CMAKE_CURRENT_BINARY_DIR}/lazy"
                     -P "${CMAKE_CURRENT_SOURCE_DIR}/lazy/check.cmake")
  # Its build compiles two files at once.
  set_tests_properties(static.lazy_fits PROPERTIES PROCESSORS 2)
else()
  message(STATUS "duet: no clang++, so the test static.lazy_fits is not added")
endif()

add_executable(duet_unit_tests
  unit/core/recording_test.cpp
  unit/core/kd_tree_test.cpp
  unit/core/reconstruction_weights_test.cpp
  unit/reduce/pca_test.cpp
  unit/reduce/lle_test.cpp
  unit/reduce/isomap_test.cpp
  unit/reduce/manifold_sculpting_test.cpp
  unit/reduce/quality_test.cpp
  unit/reduce/neighborhood_choice_test.cpp
  unit/reduce/peer_reference_test.cpp
  unit/reduce/neighborhood_test.cpp
  unit/expand/knn_expander_test.cpp
  unit/expand/linear_expander_test.cpp
  unit/map/linear_test.cpp
  unit/map/windowed_test.cpp
  unit/map/optimizers_test.cpp
  unit/map/mlp_test.cpp
  unit/map/esn_test.cpp
  unit/map/template_test.cpp
  unit/map/phase_mapper_test.cpp
  unit/model/interaction_model_test.cpp
  unit/model/session_test.cpp
  unit/model/nonlinear_model_test.cpp
  unit/model/baselines_test.cpp
  unit/model/scenario_mappers_test.cpp
  unit/model/hhi_mappers_test.cpp
  unit/model/hhi_phase_test.cpp
  unit/data/data_test.cpp
  unit/data/scenarios_test.cpp
  unit/robot/nao_test.cpp
  unit/robot/joint_map_test.cpp
  unit/robot/kinect_test.cpp
  unit/io/hhi_test.cpp
  unit/io/csv_test.cpp
  unit/io/bvh_test.cpp
  unit/filter/body_frame_test.cpp
  unit/filter/filter_test.cpp
  unit/filter/spline_test.cpp
  unit/filter/peaks_test.cpp
  unit/filter/joint_limits_test.cpp
  unit/filter/smoothing_test.cpp
  unit/filter/exaggeration_test.cpp
  unit/filter/denoise_test.cpp
  unit/filter/arcs_test.cpp
  unit/filter/anticipation_test.cpp
  unit/filter/secondary_action_test.cpp
  unit/filter/emotions_test.cpp
  unit/filter/chain_test.cpp
  unit/filter/filter_serialization_test.cpp
  unit/model/filtered_model_test.cpp
  unit/model/serialization_test.cpp
  unit/model/session_phase_test.cpp)
target_include_directories(duet_unit_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
# Every translation unit agrees on EIGEN_RUNTIME_NO_MALLOC (an ODR matter): tests of
# allocation-free steps switch Eigen's malloc check on around them; elsewhere it stays off.
# DUET_DATA_DEFAULT is where tests look for the reference data when DUET_DATA is not set.
target_compile_definitions(duet_unit_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC
                           DUET_DATA_DEFAULT="${DUET_DATA_DEFAULT}")
target_link_libraries(duet_unit_tests PRIVATE duet::duet duet_warnings GTest::gtest_main)
if(TARGET duet::config)  # the configuration-file loader, when toml++ is installed
  target_sources(duet_unit_tests PRIVATE unit/filter/config_test.cpp)
  target_link_libraries(duet_unit_tests PRIVATE duet::config)
endif()
if(TARGET duet::store)  # the behavior store, when SQLite is installed
  target_sources(duet_unit_tests PRIVATE unit/store/sqlite_store_test.cpp)
  target_link_libraries(duet_unit_tests PRIVATE duet::store)
endif()
# The unit tests build as one translation unit per folder of tests/unit (a CMake unity
# build): a folder's files include the same headers and instantiate the same templates, and
# compiled one by one each file would do that again (the unit-test target took 309 s to build
# this way and 684 s file by file, g++ -O2 -g1 on two cores). Each file keeps its names in an
# anonymous namespace inside one named after the file, so their names cannot collide;
# macros do not leak because the test files define none. DUET_UNITY_TESTS=OFF builds them
# file by file, for a quick rebuild of one edited file.
if(DUET_UNITY_TESTS)
  get_target_property(unit_sources duet_unit_tests SOURCES)
  foreach(source IN LISTS unit_sources)
    get_filename_component(folder "${source}" DIRECTORY)
    get_filename_component(folder "${folder}" NAME)
    set_source_files_properties("${source}" PROPERTIES UNITY_GROUP "${folder}")
  endforeach()
  set_target_properties(duet_unit_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
endif()
gtest_discover_tests(duet_unit_tests DISCOVERY_TIMEOUT 60)

# Real-time executables: every translation unit agrees on EIGEN_RUNTIME_NO_MALLOC (an ODR
# matter), the executable counts every global operator new (tests/support/counting_new.hpp),
# and assertions stay on in every build type, so Eigen's malloc check (an eigen_assert) fires
# in the optimised build too. A prefix keeps the counter's self-check, in every such
# executable, from appearing twice under one name.
function(duet_realtime_test target source prefix)
  add_executable(${target} ${source})
  target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(${target} PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(${target} PRIVATE -UNDEBUG)
  target_link_libraries(${target} PRIVATE ${ARGN} duet_warnings GTest::gtest_main)
  if(NOT prefix STREQUAL "")
    gtest_discover_tests(${target} TEST_PREFIX "${prefix}" DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()
duet_realtime_test(duet_realtime_tests realtime/session_alloc_test.cpp "" duet::duet)
# The phase mapper's live path (masked steps, start poses).
duet_realtime_test(duet_phase_realtime_tests realtime/phase_alloc_test.cpp "phase_realtime."
                   duet::duet)

# The live server against real loopback sockets (examples/live/): disconnects, malformed and
# truncated packets, a client that never reads, the confidence mask of a model that takes masks.
if(TARGET duet_live)
  add_executable(duet_live_tests examples/live_server_test.cpp)
  target_include_directories(duet_live_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(duet_live_tests PRIVATE duet_live duet_warnings GTest::gtest_main)
  gtest_discover_tests(duet_live_tests DISCOVERY_TIMEOUT 60)
  # The server's tick allocation-free: every operator new of the process counted while a
  # client streams (its own loop thread included).
  duet_realtime_test(duet_live_realtime_tests realtime/live_alloc_test.cpp "live_realtime."
                     duet_live)
endif()

# The README's usage example, cut out of README.md and compiled, so the README cannot rot.
file(READ "${PROJECT_SOURCE_DIR}/README.md" duet_readme)
string(REGEX MATCH "<!-- usage -->[ \t\r\n]*```cpp\n(.*)\n```[ \t\r\n]*<!-- /usage -->" _ "${duet_readme}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "README.md has no ```cpp block between <!-- usage --> and <!-- /usage -->")
endif()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/readme_usage.cpp" CONTENT "${CMAKE_MATCH_1}\n" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/README.md")
add_executable(duet_readme_usage "${CMAKE_CURRENT_BINARY_DIR}/readme_usage.cpp")
target_link_libraries(duet_readme_usage PRIVATE duet::duet duet_warnings)
add_test(NAME readme.usage COMMAND duet_readme_usage)

# Package tests: stage an install and build a find_package consumer against it; build an
# add_subdirectory consumer from the source tree.
set(duet_stage "${CMAKE_CURRENT_BINARY_DIR}/stage")
add_test(NAME package.stage
  COMMAND "${CMAKE_COMMAND}" --install "${PROJECT_BINARY_DIR}" --prefix "${duet_stage}")
set_tests_properties(package.stage PROPERTIES FIXTURES_SETUP duet_staged)
add_test(NAME package.find_package
  COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test
    "${CMAKE_CURRENT_SOURCE_DIR}/package/find_package"
    "${CMAKE_CURRENT_BINARY_DIR}/package/find_package"
    --build-generator "${CMAKE_GENERATOR}"
    --build-options "-DCMAKE_PREFIX_PATH=${duet_stage}" "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    --test-command duet_consumer)
set_tests_properties(package.find_package PROPERTIES FIXTURES_REQUIRED duet_staged)
add_test(NAME package.add_subdirectory
  COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test
    "${CMAKE_CURRENT_SOURCE_DIR}/package/add_subdirectory"
    "${CMAKE_CURRENT_BINARY_DIR}/package/add_subdirectory"
    --build-generator "${CMAKE_GENERATOR}"
    --build-options "-DDUET_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    --test-command duet_consumer)
