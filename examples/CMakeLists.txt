find_package(CLI11 CONFIG REQUIRED)

add_executable(arm_mirroring arm_mirroring.cpp)
target_link_libraries(arm_mirroring PRIVATE duet::duet duet_warnings CLI11::CLI11)

if(BUILD_TESTING AND DUET_BUILD_TESTS)
  # The main example runs end to end as a test, writing into the build tree.
  add_test(NAME example.arm_mirroring
    COMMAND arm_mirroring --out "${CMAKE_CURRENT_BINARY_DIR}/arm_mirroring_out")
endif()

add_executable(compare_mappers compare_mappers.cpp)
target_link_libraries(compare_mappers PRIVATE duet::duet duet_warnings CLI11::CLI11)
if(BUILD_TESTING AND DUET_BUILD_TESTS)
  add_test(NAME example.compare_mappers COMMAND compare_mappers --synthetic-only)
endif()

add_executable(emotions emotions.cpp)
target_link_libraries(emotions PRIVATE duet::duet duet_warnings CLI11::CLI11)
if(TARGET duet::config)
  target_link_libraries(emotions PRIVATE duet::config)
  target_compile_definitions(emotions PRIVATE DUET_EXAMPLES_HAVE_CONFIG)
endif()
if(BUILD_TESTING AND DUET_BUILD_TESTS)
  set(duet_emotions_args --out "${CMAKE_CURRENT_BINARY_DIR}/emotions_out")
  if(TARGET duet::config)
    list(APPEND duet_emotions_args --config "${CMAKE_CURRENT_SOURCE_DIR}/emotions.toml")
  endif()
  add_test(NAME example.emotions COMMAND emotions ${duet_emotions_args})
endif()
