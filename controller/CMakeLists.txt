# The controller's rooms (docs/architecture.md). cli/ is a library of its own below: the one place
# that wires in the simulation.
set(_rooms cycle loop walk capture playback advice demonstration policy evaluation study regress runtime)
set(_sources)
foreach(_room IN LISTS _rooms)
  file(GLOB _room_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_room}/*.cpp)
  list(APPEND _sources ${_room_sources})
endforeach()
add_library(gaitcoach_controller STATIC ${_sources})
target_link_libraries(gaitcoach_controller
  PUBLIC gaitcoach_robot gaitcoach_teacher_bot gaitcoach_reports nlohmann_json::nlohmann_json
         Threads::Threads
  PRIVATE yaml-cpp
  PRIVATE gaitcoach_warnings)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/study/build_info.cpp PROPERTIES
  COMPILE_DEFINITIONS "GAITCOACH_VERSION=\"${PROJECT_VERSION}\""
  INCLUDE_DIRECTORIES ${PROJECT_BINARY_DIR}/generated
  # The commit's header changes at every commit: kept out of a unity batch, so that only this
  # file is compiled again.
  SKIP_UNITY_BUILD_INCLUSION ON)
add_dependencies(gaitcoach_controller gaitcoach_git_commit)

# The command line is the one place where the simulation is wired in.
file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(gaitcoach_cli STATIC ${_cli_sources})
target_link_libraries(gaitcoach_cli PUBLIC gaitcoach_controller gaitcoach_sim PRIVATE gaitcoach_warnings)

add_executable(gaitcoach ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cc)
target_link_libraries(gaitcoach PRIVATE gaitcoach_cli gaitcoach_warnings)
set_target_properties(gaitcoach PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
