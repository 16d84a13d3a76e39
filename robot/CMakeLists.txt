add_subdirectory(io)

set(_urdf ${CMAKE_CURRENT_SOURCE_DIR}/models/nao.urdf)
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_nao_urdf.cpp)
add_custom_command(OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DIN=${_urdf} -DOUT=${_embedded} -DSYMBOL=kNaoUrdf
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${_urdf} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding robot/models/nao.urdf")

file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gaitcoach_robot STATIC ${_sources} ${_embedded})
target_include_directories(gaitcoach_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gaitcoach_robot SYSTEM PUBLIC ${urdfdom_INCLUDE_DIRS})
target_link_libraries(gaitcoach_robot
  PUBLIC gaitcoach_io Eigen3::Eigen ${urdfdom_LIBRARIES} msgpackc-cxx
  PRIVATE assimp::assimp gaitcoach_warnings)
target_compile_definitions(gaitcoach_robot PUBLIC EIGEN_MPL2_ONLY)
