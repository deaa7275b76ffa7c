cmake_minimum_required(VERSION 3.23...3.31)

# The version has one source: include/duet/version.hpp.
file(STRINGS include/duet/version.hpp duet_version_lines REGEX "#define DUET_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(part MAJOR MINOR PATCH)
  string(REGEX MATCH "DUET_VERSION_${part} ([0-9]+)" _ "${duet_version_lines}")
  set(duet_version_${part} "${CMAKE_MATCH_1}")
endforeach()

project(duet
  VERSION ${duet_version_MAJOR}.${duet_version_MINOR}.${duet_version_PATCH}
  DESCRIPTION "Two-person interaction models learned from demonstration, driven live"
  LANGUAGES CXX)

option(DUET_BUILD_TESTS "Build duet's tests" ${PROJECT_IS_TOP_LEVEL})
option(DUET_BUILD_EXAMPLES "Build duet's examples" ${PROJECT_IS_TOP_LEVEL})
option(DUET_BUILD_BENCHMARKS "Build duet's Google Benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(DUET_BUILD_DOCS "Add the Doxygen 'docs' target" ${PROJECT_IS_TOP_LEVEL})
option(DUET_INSTALL "Generate duet's install rules" ${PROJECT_IS_TOP_LEVEL})
option(DUET_WERROR "Treat warnings as errors in duet's own targets" OFF)
option(DUET_UNITY_TESTS "Build the unit tests as one translation unit per folder of tests/unit (a unity build)" ON)
option(DUET_BUILD_FUZZERS "Build duet's libFuzzer targets and run each for a bounded time as a test (clang only)" OFF)
set(DUET_FUZZ_SECONDS 30 CACHE STRING "How long each fuzzer runs as a test, in seconds")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann 1.4 REQUIRED CONFIG)
find_package(spectra 1.0 REQUIRED CONFIG)
find_package(Threads REQUIRED)

file(GLOB_RECURSE DUET_PUBLIC_HEADERS CONFIGURE_DEPENDS
  "${PROJECT_SOURCE_DIR}/include/duet/*.hpp")
# Optional headers with a dependency of their own live in targets of their own, so the core
# needs nothing beyond Eigen, nanoflann and Spectra.
set(DUET_CONFIG_HEADERS "${PROJECT_SOURCE_DIR}/include/duet/filter/config.hpp")
file(GLOB_RECURSE DUET_STORE_HEADERS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/duet/store/*.hpp")
list(REMOVE_ITEM DUET_PUBLIC_HEADERS ${DUET_CONFIG_HEADERS} ${DUET_STORE_HEADERS})

add_library(duet INTERFACE)
add_library(duet::duet ALIAS duet)
target_compile_features(duet INTERFACE cxx_std_20)
target_sources(duet INTERFACE
  FILE_SET HEADERS BASE_DIRS "${PROJECT_SOURCE_DIR}/include" FILES ${DUET_PUBLIC_HEADERS})
target_link_libraries(duet INTERFACE Eigen3::Eigen nanoflann::nanoflann Spectra::Spectra
  Threads::Threads)

# duet::config: filter configuration files (filter/config.hpp), with toml++
# (Debian's libtomlplusplus-dev).
find_package(tomlplusplus 3 CONFIG QUIET)
if(tomlplusplus_FOUND)
  add_library(duet_config INTERFACE)
  add_library(duet::config ALIAS duet_config)
  set_target_properties(duet_config PROPERTIES EXPORT_NAME config)
  target_sources(duet_config INTERFACE
    FILE_SET HEADERS BASE_DIRS "${PROJECT_SOURCE_DIR}/include" FILES ${DUET_CONFIG_HEADERS})
  target_link_libraries(duet_config INTERFACE duet tomlplusplus::tomlplusplus)
else()
  message(STATUS "duet: toml++ not found; duet::config (filter/config.hpp) is not built")
endif()

# duet::store: the behavior store (store/sqlite_store.hpp), with SQLite (Debian's
# libsqlite3-dev).
find_package(SQLite3 3.24 QUIET)
if(SQLite3_FOUND)
  add_library(duet_store INTERFACE)
  add_library(duet::store ALIAS duet_store)
  set_target_properties(duet_store PROPERTIES EXPORT_NAME store)
  target_sources(duet_store INTERFACE
    FILE_SET HEADERS BASE_DIRS "${PROJECT_SOURCE_DIR}/include" FILES ${DUET_STORE_HEADERS})
  target_link_libraries(duet_store INTERFACE duet SQLite::SQLite3)
else()
  message(STATUS "duet: SQLite 3 not found; duet::store (store/sqlite_store.hpp) is not built")
endif()

if(DUET_BUILD_TESTS OR DUET_BUILD_EXAMPLES OR DUET_BUILD_BENCHMARKS OR DUET_BUILD_FUZZERS)
  include(cmake/duet_warnings.cmake)
endif()

if(DUET_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  set(DUET_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/duet")
  install(TARGETS duet EXPORT duetTargets FILE_SET HEADERS)
  install(EXPORT duetTargets NAMESPACE duet:: DESTINATION "${DUET_CMAKE_DIR}")
  if(TARGET duet_config)
    install(TARGETS duet_config EXPORT duetConfigTargets FILE_SET HEADERS)
    install(EXPORT duetConfigTargets NAMESPACE duet:: DESTINATION "${DUET_CMAKE_DIR}")
  endif()
  if(TARGET duet_store)
    install(TARGETS duet_store EXPORT duetStoreTargets FILE_SET HEADERS)
    install(EXPORT duetStoreTargets NAMESPACE duet:: DESTINATION "${DUET_CMAKE_DIR}")
  endif()
  configure_package_config_file(cmake/duetConfig.cmake.in
    "${PROJECT_BINARY_DIR}/duetConfig.cmake" INSTALL_DESTINATION "${DUET_CMAKE_DIR}")
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/duetConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/duetConfig.cmake"
                "${PROJECT_BINARY_DIR}/duetConfigVersion.cmake"
          DESTINATION "${DUET_CMAKE_DIR}")
  install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/duet")
endif()

if(PROJECT_IS_TOP_LEVEL AND DUET_BUILD_TESTS)
  include(CTest)
endif()
# Examples first: the tests use the examples' live-server code (target duet_live).
if(DUET_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(BUILD_TESTING AND DUET_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(DUET_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(DUET_BUILD_DOCS)
  add_subdirectory(docs)
endif()
if(DUET_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
