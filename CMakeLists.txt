cmake_minimum_required(VERSION 3.25)
project(gaitcoach VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
# Debian ships single- and double-precision Bullet side by side; we want the float64 build.
find_package(Bullet REQUIRED CONFIGS BulletConfig-float64.cmake)
# The second physics engine (issue 23): Debian's MuJoCo 2.2.2. Its CMake package names
# /usr/include/libqhull_r/, which the package does not install, as an include directory, so
# CMake rejects the imported target: the library and header are found directly instead.
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_package(OpenCVModules REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(msgpack REQUIRED CONFIG NAMES msgpack msgpackc-cxx PATHS /usr/lib/x86_64-linux-gnu/cmake/msgpackc-cxx)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Our own code is built with warnings as errors; third-party headers are SYSTEM.
add_library(gaitcoach_warnings INTERFACE)
target_compile_options(gaitcoach_warnings INTERFACE -Wall -Wextra -Werror)
# GCC 12 reports a false -Wrestrict inside libstdc++'s std::string concatenation at -O2
# (GCC bug 105329); it is noise, not a finding in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(gaitcoach_warnings INTERFACE -Wno-restrict)
endif()
# With -fsanitize=address GCC 12 to 14 report a false -Wmaybe-uninitialized inside libstdc++'s
# std::regex compiler (GCC bug 105616; GCC's manual warns that sanitizers raise the rate of
# these); four of our files use std::regex. Only the sanitizer build turns it off.
if(GAITCOACH_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(gaitcoach_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

# Sanitizers: AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer on every
# target, compile and link; any report aborts the process, so the test fails (`make sanitize`).
# -O1 keeps the stacks readable and the instrumented simulations fast enough to test.
option(GAITCOACH_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
# Declared here (used in tests/) so that the two can be checked against each other.
option(GAITCOACH_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(GAITCOACH_SANITIZE)
  if(GAITCOACH_FUZZ)
    message(FATAL_ERROR "GAITCOACH_SANITIZE=ON and GAITCOACH_FUZZ=ON cannot be combined: the "
                        "fuzzer build is clang's, with libFuzzer's own flags; use "
                        "separate build directories (`make sanitize`, `make fuzz`).")
  endif()
  set(_sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_compile_options(${_sanitize_flags} -O1 -g)
  add_link_options(${_sanitize_flags})
endif()
# The fuzz build (`make fuzz`, clang): every library instrumented for libFuzzer's coverage and
# checked by AddressSanitizer and UBSan, so a finding anywhere under a reader stops the fuzzer;
# the fuzz targets link libFuzzer itself (tests/CMakeLists.txt).
if(GAITCOACH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GAITCOACH_FUZZ=ON needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}; "
                        "use a fresh build directory.")
  endif()
  set(_fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(-fsanitize=fuzzer-no-link ${_fuzz_flags})
  add_link_options(${_fuzz_flags})
endif()

# Unity builds: each target's files are compiled in batches of GAITCOACH_UNITY_BATCH, one
# translation unit per batch. Most of a file's compile time here is not its own code but the
# templates it shares with its neighbours (GoogleTest, nlohmann::json, Eigen, std::filesystem),
# instantiated and optimised again in every unit; a batch does that once (docs/performance.md,
# "The build"). A file touched recompiles its batch. A batch lets a file that forgets an include
# compile on its neighbour's, so the sanitizer and fuzz builds (`make sanitize`, run by CI, and
# `make fuzz`) compile every file on its own; -DGAITCOACH_UNITY=OFF does so in any build.
option(GAITCOACH_UNITY "Compile each target's files in batches (a unity build)" ON)
set(GAITCOACH_UNITY_BATCH 8 CACHE STRING "Files per unity batch")
if(GAITCOACH_SANITIZE OR GAITCOACH_FUZZ)
  set(GAITCOACH_UNITY OFF)
endif()
if(GAITCOACH_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${GAITCOACH_UNITY_BATCH})
  # GCC's -Wsubobject-linkage is for headers: a class of a header that holds a type of some
  # file's anonymous namespace. In a batch every source is an included file, so it would report
  # each source's own private types; the builds without batches still check it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(gaitcoach_warnings INTERFACE -Wno-subobject-linkage)
  endif()
endif()

# ODR check (`make odr-check`, run by `make test`): a type or function that two translation units
# define differently is undefined behaviour no test sees; GCC finds it when it merges the units'
# intermediate language (-Wodr). So with GCC every object also carries that language
# (-ffat-lto-objects: the machine code is the one a compile without -flto makes, the language is
# extra), every program is linked from the machine code alone (-fno-lto), and the target
# `odr_check` merges the language of every library and of the binary's main in an incremental LTO
# link (-r -flinker-output=rel): the whole-program type merging of an LTO link, with -Wodr and
# -Wlto-type-mismatch as errors, and no code generated. The check reuses the build's own objects
# instead of compiling everything a second time. The sanitizer and fuzz builds leave it out.
option(GAITCOACH_ODR_OBJECTS "Carry GCC's intermediate language in every object, for odr_check"
       ON)
if(GAITCOACH_ODR_OBJECTS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  message(STATUS "gaitcoach: the ODR check needs GCC (-Wodr is GCC's); off for "
                 "${CMAKE_CXX_COMPILER_ID}")
  set(GAITCOACH_ODR_OBJECTS OFF)
endif()
if(GAITCOACH_SANITIZE OR GAITCOACH_FUZZ)
  set(GAITCOACH_ODR_OBJECTS OFF)
endif()
# A static library's index is written from the machine code's symbols (ar given the object format,
# so that it does not read the intermediate language through the LTO plugin): an index with the
# language's own symbols, inline functions the machine code has no copy of, would make the linker
# take a member a second time from a library listed twice.
if(GAITCOACH_ODR_OBJECTS)
  execute_process(COMMAND ${CMAKE_LINKER} --print-output-format
                  OUTPUT_VARIABLE _object_format OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _format_status ERROR_QUIET)
  if(NOT _format_status EQUAL 0 OR _object_format STREQUAL "")
    message(STATUS "gaitcoach: '${CMAKE_LINKER} --print-output-format' failed: the ODR check is off")
    set(GAITCOACH_ODR_OBJECTS OFF)
  endif()
endif()
if(GAITCOACH_ODR_OBJECTS)
  add_compile_options(-flto -ffat-lto-objects)
  add_link_options(-fno-lto)
  set(CMAKE_CXX_ARCHIVE_CREATE "<CMAKE_AR> --target=${_object_format} qc <TARGET> <LINK_FLAGS> <OBJECTS>")
  set(CMAKE_CXX_ARCHIVE_APPEND "<CMAKE_AR> --target=${_object_format} q <TARGET> <LINK_FLAGS> <OBJECTS>")
  set(CMAKE_CXX_ARCHIVE_FINISH "<CMAKE_AR> --target=${_object_format} s <TARGET>")
endif()

# The commit of the binary, for reports and the results history: found at every build (not only
# at configure time), so an incremental build after a commit names that commit.
set(GAITCOACH_GIT_COMMIT_HEADER ${PROJECT_BINARY_DIR}/generated/gaitcoach_git_commit.h)
add_custom_target(gaitcoach_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUT=${GAITCOACH_GIT_COMMIT_HEADER} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${GAITCOACH_GIT_COMMIT_HEADER}
  COMMENT "gaitcoach: the commit being built"
  VERBATIM)

enable_testing()
include(GoogleTest)

add_subdirectory(robot)
add_subdirectory(sim)
add_subdirectory(teacher_bot)
add_subdirectory(reports)
add_subdirectory(controller)
add_subdirectory(tests)

if(GAITCOACH_ODR_OBJECTS)
  set(_odr_libraries gaitcoach_io gaitcoach_robot gaitcoach_sim gaitcoach_teacher_bot
                     gaitcoach_reports gaitcoach_controller gaitcoach_cli)
  set(_odr_archives)
  foreach(_lib IN LISTS _odr_libraries)
    get_target_property(_type ${_lib} TYPE)
    if(_type STREQUAL "STATIC_LIBRARY")
      list(APPEND _odr_archives $<TARGET_FILE:${_lib}>)
    endif()
  endforeach()
  set(_odr_merged ${PROJECT_BINARY_DIR}/odr_check.o)
  set(_odr_stamp ${PROJECT_BINARY_DIR}/odr_check.stamp)
  # Every member of every library (--whole-archive), not only those the binary pulls in.
  add_custom_command(OUTPUT ${_odr_stamp}
    COMMAND ${CMAKE_CXX_COMPILER} -flto -r -flinker-output=rel -nostdlib -Wodr -Werror=odr
            -Wlto-type-mismatch -Werror=lto-type-mismatch -o ${_odr_merged}
            -Wl,--whole-archive ${_odr_archives} -Wl,--no-whole-archive
            $<TARGET_OBJECTS:gaitcoach>
    COMMAND ${CMAKE_COMMAND} -E remove ${_odr_merged}
    COMMAND ${CMAKE_COMMAND} -E touch ${_odr_stamp}
    DEPENDS gaitcoach ${_odr_libraries}
    COMMENT "gaitcoach: the One Definition Rule across every library and the binary"
    COMMAND_EXPAND_LISTS
    VERBATIM)
  add_custom_target(odr_check DEPENDS ${_odr_stamp})
else()
  add_custom_target(odr_check
    COMMAND ${CMAKE_COMMAND} -E echo "odr_check: this build's objects carry no GCC intermediate "
            "language (GAITCOACH_ODR_OBJECTS is off: a compiler other than GCC, a sanitizer or "
            "fuzz build, or -DGAITCOACH_ODR_OBJECTS=OFF); configure a GCC build with it on"
    COMMAND ${CMAKE_COMMAND} -E false
    VERBATIM)
endif()
