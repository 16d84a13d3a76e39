file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
                                     ${CMAKE_CURRENT_SOURCE_DIR}/walk/*.cpp)
add_library(gaitcoach_controller STATIC ${_sources})
target_link_libraries(gaitcoach_controller
  PUBLIC gaitcoach_robot gaitcoach_teacher_bot gaitcoach_reports nlohmann_json::nlohmann_json
         Threads::Threads
  PRIVATE yaml-cpp
  PRIVATE gaitcoach_warnings)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/build_info.cpp PROPERTIES
  COMPILE_DEFINITIONS "GAITCOACH_VERSION=\"${PROJECT_VERSION}\""
  INCLUDE_DIRECTORIES ${PROJECT_BINARY_DIR}/generated)
add_dependencies(gaitcoach_controller gaitcoach_git_commit)

# The command line is the one place where the simulation is wired in.
file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(gaitcoach_cli STATIC ${_cli_sources})
target_link_libraries(gaitcoach_cli PUBLIC gaitcoach_controller gaitcoach_sim PRIVATE gaitcoach_warnings)

add_executable(gaitcoach ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(gaitcoach PRIVATE gaitcoach_cli gaitcoach_warnings)
set_target_properties(gaitcoach PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
