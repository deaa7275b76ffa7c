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

# The live pair (thesis 4.5, 6.5, 6.7): a loopback TCP server running a Session on Kinect-style
# packets, and a client that replays a recording and measures latency. Their shared code is in
# examples/live/, which the live-server tests and the packet fuzzer also use.
add_library(duet_live INTERFACE)
target_include_directories(duet_live INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(duet_live INTERFACE duet::duet Threads::Threads)
add_executable(live_server live_server.cpp)
target_link_libraries(live_server PRIVATE duet_live duet_warnings CLI11::CLI11)
add_executable(live_client live_client.cpp)
target_link_libraries(live_client PRIVATE duet_live duet_warnings CLI11::CLI11)
if(BUILD_TESTING AND DUET_BUILD_TESTS)
  # One command demo: the client starts a server in-process and replays the user twice, fast.
  add_test(NAME example.live COMMAND live_client --spawn-server --fast --repeat 2)
  # Learn and save, then serve the saved model (a load failure fails the second test).
  set(duet_live_model "${CMAKE_CURRENT_BINARY_DIR}/arm_mirroring.duetmodel")
  add_test(NAME example.live_server_save
    COMMAND live_server --seconds 0.2 --save-model "${duet_live_model}")
  add_test(NAME example.live_server_load COMMAND live_server --seconds 0.2 --model "${duet_live_model}")
  set_tests_properties(example.live_server_save PROPERTIES FIXTURES_SETUP duet_live_model)
  set_tests_properties(example.live_server_load PROPERTIES FIXTURES_REQUIRED duet_live_model)
endif()
