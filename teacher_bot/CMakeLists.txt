# libxwiimote (Debian's libxwiimote-dev) reads a real Wiimote; found through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(XWIIMOTE REQUIRED IMPORTED_TARGET libxwiimote)

file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gaitcoach_teacher_bot STATIC ${_sources})
target_link_libraries(gaitcoach_teacher_bot PUBLIC gaitcoach_robot
                      PRIVATE PkgConfig::XWIIMOTE gaitcoach_warnings)
