file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(_sources)
  add_library(gaitcoach_reports STATIC ${_sources})
  target_include_directories(gaitcoach_reports PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(gaitcoach_reports
    PUBLIC gaitcoach_robot OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::videoio SQLite::SQLite3
           nlohmann_json::nlohmann_json
    PRIVATE gaitcoach_warnings)
else()
  add_library(gaitcoach_reports INTERFACE)
  target_include_directories(gaitcoach_reports INTERFACE ${PROJECT_SOURCE_DIR})
endif()
