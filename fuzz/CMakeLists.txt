# libFuzzer targets: the model loader, the BVH and CSV readers and the Kinect packet parser,
# each under AddressSanitizer and UndefinedBehaviorSanitizer. With tests on, each runs for
# DUET_FUZZ_SECONDS as a test; a crash, a leak, undefined behaviour or an exception other than
# duet::Error fails it. New inputs go to the build tree, never into the source tree.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DUET_BUILD_FUZZERS needs clang++ (libFuzzer); the compiler is ${CMAKE_CXX_COMPILER_ID}")
endif()

set(duet_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                    -fno-omit-frame-pointer)
set(duet_fuzz_seed_dir "${CMAKE_CURRENT_BINARY_DIR}/seeds")
set(duet_fuzz_work_dir "${CMAKE_CURRENT_BINARY_DIR}/work")

function(duet_add_fuzzer name)  # duet_add_fuzzer(NAME [LIBS...]): target NAME_fuzz
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_compile_options(${name}_fuzz PRIVATE ${duet_fuzz_flags})
  target_link_options(${name}_fuzz PRIVATE ${duet_fuzz_flags})
  target_link_libraries(${name}_fuzz PRIVATE duet::duet duet_warnings ${ARGN})
endfunction()

duet_add_fuzzer(model)
duet_add_fuzzer(bvh)
duet_add_fuzzer(csv)
duet_add_fuzzer(packet)
target_include_directories(packet_fuzz PRIVATE "${PROJECT_SOURCE_DIR}/examples")  # live/protocol.hpp

# Writes small saved models as the model loader's seeds.
add_executable(duet_model_seeds model_seeds.cpp)
target_link_libraries(duet_model_seeds PRIVATE duet::duet duet_warnings)
# Rewrites fuzz/corpus/packet (valid and edge-case packets and requests); not run by the tests.
add_executable(duet_packet_seeds packet_seeds.cpp)
target_include_directories(duet_packet_seeds PRIVATE "${PROJECT_SOURCE_DIR}/examples")
target_link_libraries(duet_packet_seeds PRIVATE duet::duet duet_warnings)

if(BUILD_TESTING AND DUET_BUILD_TESTS)
  if(NOT DEFINED DUET_DATA_DEFAULT)
    set(DUET_DATA_DEFAULT "${PROJECT_SOURCE_DIR}/../shared/data")
  endif()
  add_test(NAME fuzz.model_seeds COMMAND duet_model_seeds "${duet_fuzz_seed_dir}/model")
  set_tests_properties(fuzz.model_seeds PROPERTIES FIXTURES_SETUP duet_model_seeds)

  # run_fuzzer.sh FUZZER SECONDS WORK-DIR SEED-DIR...: seeds are read, never written.
  set(duet_run_fuzzer bash "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh")
  add_test(NAME fuzz.model COMMAND ${duet_run_fuzzer} $<TARGET_FILE:model_fuzz>
    ${DUET_FUZZ_SECONDS} "${duet_fuzz_work_dir}/model" "${duet_fuzz_seed_dir}/model")
  set_tests_properties(fuzz.model PROPERTIES FIXTURES_REQUIRED duet_model_seeds)
  add_test(NAME fuzz.bvh COMMAND ${duet_run_fuzzer} $<TARGET_FILE:bvh_fuzz>
    ${DUET_FUZZ_SECONDS} "${duet_fuzz_work_dir}/bvh"
    "${CMAKE_CURRENT_SOURCE_DIR}/corpus/bvh" "data:cmu")
  add_test(NAME fuzz.csv COMMAND ${duet_run_fuzzer} $<TARGET_FILE:csv_fuzz>
    ${DUET_FUZZ_SECONDS} "${duet_fuzz_work_dir}/csv" "${CMAKE_CURRENT_SOURCE_DIR}/corpus/csv")
  add_test(NAME fuzz.packet COMMAND ${duet_run_fuzzer} $<TARGET_FILE:packet_fuzz>
    ${DUET_FUZZ_SECONDS} "${duet_fuzz_work_dir}/packet" "${CMAKE_CURRENT_SOURCE_DIR}/corpus/packet")
  set_tests_properties(fuzz.model fuzz.bvh fuzz.csv fuzz.packet PROPERTIES
    LABELS fuzz TIMEOUT 300 ENVIRONMENT "DUET_DATA_DEFAULT=${DUET_DATA_DEFAULT}")
endif()
