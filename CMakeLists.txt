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

# ODR check: everything compiled for link-time optimisation, and every link fails on a One
# Definition Rule violation GCC finds across translation units (-Wodr, as an error): two rooms
# defining one name differently in one binary is undefined behaviour no test sees. Its own build
# directory (`make odr-check`, run by `make test`); unoptimised, as it only has to link.
option(GAITCOACH_ODR_CHECK "Link everything with -flto -Werror=odr to find ODR violations" OFF)
if(GAITCOACH_ODR_CHECK)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    message(FATAL_ERROR "GAITCOACH_ODR_CHECK=ON needs GCC (-Wodr is GCC's), not "
                        "${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Static libraries of LTO objects need GCC's archiver plugin.
  set(CMAKE_AR ${CMAKE_CXX_COMPILER_AR})
  set(CMAKE_RANLIB ${CMAKE_CXX_COMPILER_RANLIB})
  add_compile_options(-flto -fno-fat-lto-objects -Wodr)
  add_link_options(-flto=2 -Wodr -Werror=odr -Werror=lto-type-mismatch)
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
