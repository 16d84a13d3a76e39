# Plain file utilities (CSV tables, atomic writes, JSON files, FNV-1a) in the lowest room, free of
# OpenCV and of the simulation: every room that reads or writes a file uses these.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gaitcoach_io STATIC ${_sources})
target_include_directories(gaitcoach_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gaitcoach_io PUBLIC nlohmann_json::nlohmann_json PRIVATE gaitcoach_warnings)
