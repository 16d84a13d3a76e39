# One test executable per room (tests/<room>/, with tests/controller/ in the controller's rooms),
# discovered by ctest. Each room's tests link only what that room may use; tests/cli/ holds the
# tests that run the `gaitcoach` binary as a subprocess. Every test is labelled `fast` except the
# end-to-end pipeline run (test_end_to_end, label `slow`): `ctest -L fast` skips it; and the
# pipeline run twice, with and without shards (test_long, label `long`), which `make test` leaves
# to `make test-long`.
set(_libs_robot gaitcoach_robot)
set(_libs_sim gaitcoach_sim)
set(_libs_teacher_bot gaitcoach_teacher_bot gaitcoach_controller)
set(_libs_reports gaitcoach_reports)
set(_libs_controller gaitcoach_cli)
set(_libs_cli gaitcoach_cli)
set(_libs_end_to_end gaitcoach_cli)
set(_libs_long gaitcoach_cli)
set(_slow_tests ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_pipeline.cpp)
set(_long_tests ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_pipeline_shards.cpp)
set(_tests_end_to_end ${_slow_tests})
set(_tests_long ${_long_tests})
foreach(room robot sim teacher_bot reports controller cli)
  file(GLOB_RECURSE _tests_${room} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/*.cpp)
  list(REMOVE_ITEM _tests_${room} ${_slow_tests} ${_long_tests})
endforeach()
# The test programs' own code is compiled at -O2 in a Release build, not CMake's -O3: what they
# test is the libraries, linked as the binary links them, and -O3 costs a batch of test files
# 27 % more compile time (docs/performance.md, "The build") for scaffolding whose speed does not
# matter. The benchmarks keep the build's flags.
set(_test_optimization $<$<CONFIG:Release>:-O2>)
# The tests' helpers (tests/support/), compiled once for every test program.
add_library(gaitcoach_test_support OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cc)
target_include_directories(gaitcoach_test_support PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gaitcoach_test_support PRIVATE GTest::gtest gaitcoach_warnings)
target_compile_options(gaitcoach_test_support PRIVATE ${_test_optimization})
target_compile_definitions(gaitcoach_test_support PRIVATE
  GAITCOACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GAITCOACH_BINARY="$<TARGET_FILE:gaitcoach>"
  GAITCOACH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
foreach(room robot sim controller cli teacher_bot reports end_to_end long)
  if(_tests_${room})
    add_executable(test_${room} ${_tests_${room}} $<TARGET_OBJECTS:gaitcoach_test_support>)
    target_include_directories(test_${room} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_options(test_${room} PRIVATE ${_test_optimization})
    target_link_libraries(test_${room} PRIVATE ${_libs_${room}} GTest::gtest GTest::gtest_main
                                               GTest::gmock gaitcoach_warnings)
    target_compile_definitions(test_${room} PRIVATE
      GAITCOACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      GAITCOACH_BINARY="$<TARGET_FILE:gaitcoach>"
      GAITCOACH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
    if(room MATCHES "^(controller|cli|end_to_end|long)$")
      add_dependencies(test_${room} gaitcoach)
    endif()
    # The slow test is given a high cost so that `ctest -j` starts it first, beside the fast ones,
    # instead of last and alone.
    set(_label fast)
    set(_cost 1)
    if(room STREQUAL "end_to_end")
      set(_label slow)
      set(_cost 1000)
    elseif(room STREQUAL "long")
      set(_label long)
      set(_cost 2000)
    endif()
    gtest_discover_tests(test_${room} DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "GAITCOACH_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp" LABELS ${_label}
                 COST ${_cost})
  endif()
endforeach()

# The Slurm tests (tests/slurm/): `--executor slurm` on a one-node cluster that
# scripts/slurm-single-node brings up before them (installing Slurm and munge through
# scripts/install-deps) and takes down after, by its own pids: ctest's fixture slurm_cluster. They
# take the machine's cores one after another (RESOURCE_LOCK), and the label `slurm`
# (`ctest -LE slurm` leaves them out).
set(_slurm_state ${CMAKE_CURRENT_BINARY_DIR}/slurm-cluster)
add_executable(test_slurm ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm.cpp
                          $<TARGET_OBJECTS:gaitcoach_test_support>)
target_include_directories(test_slurm PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(test_slurm PRIVATE ${_test_optimization})
target_link_libraries(test_slurm PRIVATE gaitcoach_cli GTest::gtest GTest::gtest_main GTest::gmock
                                         gaitcoach_warnings)
target_compile_definitions(test_slurm PRIVATE
  GAITCOACH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GAITCOACH_BINARY="$<TARGET_FILE:gaitcoach>"
  GAITCOACH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  GAITCOACH_SLURM_CONF="${_slurm_state}/slurm.conf")
add_dependencies(test_slurm gaitcoach)
add_test(NAME slurm.cluster_up
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm-single-node up ${_slurm_state})
add_test(NAME slurm.cluster_down
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm-single-node down ${_slurm_state})
set_tests_properties(slurm.cluster_up PROPERTIES FIXTURES_SETUP slurm_cluster LABELS slurm
                                                 RESOURCE_LOCK slurm)
set_tests_properties(slurm.cluster_down PROPERTIES FIXTURES_CLEANUP slurm_cluster LABELS slurm
                                                   RESOURCE_LOCK slurm)
gtest_discover_tests(test_slurm DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "GAITCOACH_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp" LABELS slurm FIXTURES_REQUIRED slurm_cluster RESOURCE_LOCK slurm TIMEOUT 900)

# Benchmarks (Google Benchmark): built with everything, run by `make bench`, never by ctest.
# `make sanitize` leaves them out (GAITCOACH_BENCHMARKS=OFF): they are no test, and an
# instrumented benchmark measures the sanitizers.
option(GAITCOACH_BENCHMARKS "Build the benchmarks (tests/bench/)" ON)
set(_benches)
if(GAITCOACH_BENCHMARKS)
  file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
endif()
foreach(_b IN LISTS _benches)
  get_filename_component(_name ${_b} NAME_WE)
  add_executable(${_name} ${_b})
  target_link_libraries(${_name} PRIVATE gaitcoach_cli benchmark::benchmark gaitcoach_warnings)
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()

# Fuzz targets (tests/fuzz/): one per thing gaitcoach reads from a user or a robot, each an
# LLVMFuzzerTestOneInput over the reader, with a committed seed corpus in
# tests/fuzz/corpus/<target>/. Every build links each into a replay driver that feeds it every
# committed corpus file, a fast test (fuzz.replay.<target>), so a fixed crash stays fixed without
# clang. With clang and -DGAITCOACH_FUZZ=ON (`make fuzz`, build-fuzz/) they are also linked with
# libFuzzer as fuzz/<target>; the top-level CMakeLists.txt instruments every library for it.
set(_fuzz_libs_lola_decoder_fuzz gaitcoach_robot)
set(_fuzz_libs_urdf_fuzz gaitcoach_robot)
set(_fuzz_libs_uncertainty_fuzz gaitcoach_sim)
set(_fuzz_libs_cycle_dir_fuzz gaitcoach_controller)
set(_fuzz_libs_demo_dir_fuzz gaitcoach_controller)
set(_fuzz_libs_policy_dir_fuzz gaitcoach_controller)
set(_fuzz_libs_scenario_fuzz gaitcoach_controller)
set(_fuzz_libs_baseline_fuzz gaitcoach_controller)
set(GAITCOACH_FUZZ_TARGETS lola_decoder_fuzz urdf_fuzz uncertainty_fuzz cycle_dir_fuzz
    demo_dir_fuzz policy_dir_fuzz scenario_fuzz baseline_fuzz)
# The replay drivers' main, compiled once for all of them.
add_library(gaitcoach_fuzz_replay_main OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cc)
target_link_libraries(gaitcoach_fuzz_replay_main PRIVATE gaitcoach_warnings)
foreach(_t IN LISTS GAITCOACH_FUZZ_TARGETS)
  set(_src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${_t}.cc)
  set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${_t})
  if(GAITCOACH_FUZZ)
    add_executable(${_t} ${_src})
    target_compile_options(${_t} PRIVATE -fsanitize=fuzzer)
    target_link_options(${_t} PRIVATE -fsanitize=fuzzer)
    target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${_t} PRIVATE ${_fuzz_libs_${_t}} gaitcoach_warnings)
    set_target_properties(${_t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  endif()
  add_executable(${_t}_replay ${_src} $<TARGET_OBJECTS:gaitcoach_fuzz_replay_main>)
  target_include_directories(${_t}_replay PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${_t}_replay PRIVATE ${_fuzz_libs_${_t}} gaitcoach_warnings)
  set_target_properties(${_t}_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                ${PROJECT_BINARY_DIR}/fuzz)
  add_test(NAME fuzz.replay.${_t} COMMAND ${_t}_replay ${_corpus})
  set_tests_properties(fuzz.replay.${_t} PROPERTIES LABELS fast)
endforeach()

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
