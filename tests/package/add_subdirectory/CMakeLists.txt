cmake_minimum_required(VERSION 3.23)
project(duet_add_subdirectory_consumer LANGUAGES CXX)
# Pulled in as a subproject, duet adds no tests, examples or install rules of its own.
add_subdirectory("${DUET_SOURCE_DIR}" duet)
add_executable(duet_consumer ../consumer.cpp)
target_link_libraries(duet_consumer PRIVATE duet::duet)
if(TARGET duet_unit_tests OR TARGET arm_mirroring)
  message(FATAL_ERROR "duet added its own targets when used by add_subdirectory")
endif()
