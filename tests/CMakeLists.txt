# One test executable per room (tests/<room>/test_*.cpp), discovered by ctest.
# Each room's tests link only what that room may use, plus the command line for the rooms whose
# tests drive the `gaitcoach` binary.
set(_libs_robot gaitcoach_robot)
set(_libs_sim gaitcoach_sim)
set(_libs_teacher_bot gaitcoach_teacher_bot gaitcoach_controller)
set(_libs_reports gaitcoach_reports)
set(_libs_controller gaitcoach_cli)
foreach(room robot sim controller teacher_bot reports)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/*.cpp)
  if(_tests)
    add_executable(test_${room} ${_tests} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cc)
    target_include_directories(test_${room} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(test_${room} PRIVATE ${_libs_${room}} GTest::gtest GTest::gtest_main
                                               GTest::gmock gaitcoach_warnings)
    target_compile_definitions(test_${room} PRIVATE
      GAITCOACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      GAITCOACH_BINARY="$<TARGET_FILE:gaitcoach>"
      GAITCOACH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
    if(room STREQUAL "controller")
      add_dependencies(test_${room} gaitcoach)
    endif()
    gtest_discover_tests(test_${room} DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "GAITCOACH_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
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
