# One test executable per room (tests/<room>/, with tests/controller/ in the controller's rooms),
# discovered by ctest. Each room's tests link only what that room may use; tests/cli/ holds the
# tests that run the `gaitcoach` binary as a subprocess. Every test is labelled `fast` except the
# end-to-end pipeline run (test_end_to_end, label `slow`): `ctest -L fast` skips it.
set(_libs_robot gaitcoach_robot)
set(_libs_sim gaitcoach_sim)
set(_libs_teacher_bot gaitcoach_teacher_bot gaitcoach_controller)
set(_libs_reports gaitcoach_reports)
set(_libs_controller gaitcoach_cli)
set(_libs_cli gaitcoach_cli)
set(_libs_end_to_end gaitcoach_cli)
set(_slow_tests ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_pipeline.cpp)
set(_tests_end_to_end ${_slow_tests})
foreach(room robot sim teacher_bot reports controller cli)
  file(GLOB_RECURSE _tests_${room} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/*.cpp)
  list(REMOVE_ITEM _tests_${room} ${_slow_tests})
endforeach()
foreach(room robot sim controller cli teacher_bot reports end_to_end)
  if(_tests_${room})
    add_executable(test_${room} ${_tests_${room}} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cc)
    target_include_directories(test_${room} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(test_${room} PRIVATE ${_libs_${room}} GTest::gtest GTest::gtest_main
                                               GTest::gmock gaitcoach_warnings)
    target_compile_definitions(test_${room} PRIVATE
      GAITCOACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      GAITCOACH_BINARY="$<TARGET_FILE:gaitcoach>"
      GAITCOACH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
    if(room MATCHES "^(controller|cli|end_to_end)$")
      add_dependencies(test_${room} gaitcoach)
    endif()
    # The slow test is given a high cost so that `ctest -j` starts it first, beside the fast ones,
    # instead of last and alone.
    set(_label fast)
    set(_cost 1)
    if(room STREQUAL "end_to_end")
      set(_label slow)
      set(_cost 1000)
    endif()
    gtest_discover_tests(test_${room} DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "GAITCOACH_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp" LABELS ${_label}
                 COST ${_cost})
  endif()
endforeach()

# Benchmarks (Google Benchmark): built with everything, run by `make bench`, never by ctest.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
foreach(_b IN LISTS _benches)
  get_filename_component(_name ${_b} NAME_WE)
  add_executable(${_name} ${_b})
  target_link_libraries(${_name} PRIVATE gaitcoach_cli benchmark::benchmark gaitcoach_warnings)
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()

# libFuzzer target for the LoLA decoders, built only with clang and -DGAITCOACH_FUZZ=ON
# (`make fuzz` configures build-fuzz that way). gaitcoach_robot is instrumented for coverage
# and AddressSanitizer; only the fuzzer itself links libFuzzer's main. The option is declared in
# the top-level CMakeLists.txt.
if(GAITCOACH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GAITCOACH_FUZZ=ON needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}; "
                        "use a fresh build directory.")
  endif()
  target_compile_options(gaitcoach_robot PRIVATE -fsanitize=fuzzer-no-link,address)
  target_link_options(gaitcoach_robot INTERFACE -fsanitize=address)
  add_executable(lola_decoder_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/lola_decoder_fuzz.cc)
  target_include_directories(lola_decoder_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(lola_decoder_fuzz PRIVATE -fsanitize=fuzzer,address)
  target_link_options(lola_decoder_fuzz PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(lola_decoder_fuzz PRIVATE gaitcoach_robot gaitcoach_warnings)
  set_target_properties(lola_decoder_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                     ${PROJECT_BINARY_DIR}/fuzz)
endif()

# The include-direction check (docs/architecture.md): every room's #include lines against the
# arrows; and the same script on a tree with deliberate violations, where it must fail.
set(_include_check ${CMAKE_CURRENT_SOURCE_DIR}/architecture/include_direction.cmake)
add_test(NAME architecture.include_direction
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${_include_check})
add_test(NAME architecture.include_direction_fails_on_a_violation
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/architecture/bad_tree
                 -P ${_include_check})
set_tests_properties(architecture.include_direction_fails_on_a_violation PROPERTIES
  PASS_REGULAR_EXPRESSION "3 include\\(s\\) against the arrows")
set_tests_properties(architecture.include_direction
                     architecture.include_direction_fails_on_a_violation PROPERTIES LABELS fast)
