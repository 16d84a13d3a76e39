file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gaitcoach_sim STATIC ${_sources})
target_include_directories(gaitcoach_sim SYSTEM PUBLIC /usr/include/bullet)
target_include_directories(gaitcoach_sim SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
target_compile_definitions(gaitcoach_sim PUBLIC BT_USE_DOUBLE_PRECISION)
target_link_libraries(gaitcoach_sim
  PUBLIC gaitcoach_robot BulletDynamics-float64 BulletCollision-float64 LinearMath-float64
  PRIVATE ${MUJOCO_LIBRARY}
  PRIVATE gaitcoach_warnings)
