# The include-direction check (docs/architecture.md): reads the #include lines of every source
# file of the rooms and fails, naming file, line and rule, when a room includes one it may not.
#   cmake -DSOURCE_DIR=<tree> -P tests/architecture/include_direction.cmake
# ctest runs it on the source tree, and on tests/architecture/bad_tree, where it must fail.

cmake_minimum_required(VERSION 3.25)

if(NOT SOURCE_DIR)
  message(FATAL_ERROR "include_direction: pass -DSOURCE_DIR=<the tree to check>")
endif()

# Who may include whom, by top-level room (ARCHITECTURE.md's table). tests/ may include anything.
set(_may_robot robot)
set(_may_sim robot sim)
set(_may_teacher_bot robot teacher_bot)
set(_may_reports robot reports)
set(_may_controller robot reports controller)
# The controller's wiring rooms: the only ones that may also see the simulation and the teacher.
set(_wiring study cli)
# Known exceptions, to be removed rather than added to: phases 2 and 3 hand the teacher the robot
# through teacher_bot's own interfaces (Teacher, SeenTrial, AdviceRound).
set(_exceptions
    "controller/advice/advice_session.hpp:teacher_bot/advice_teacher.hpp"
    "controller/advice/advice_session.cpp:teacher_bot/seen_trial.hpp"
    "controller/demonstration/demonstration_session.hpp:teacher_bot/seen_trial.hpp"
    "controller/demonstration/demonstration_session.hpp:teacher_bot/teacher.hpp")

set(_violations)
set(_files_read 0)
foreach(_room robot sim teacher_bot reports controller)
  file(GLOB_RECURSE _files RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/${_room}/*.hpp
       ${SOURCE_DIR}/${_room}/*.cpp ${SOURCE_DIR}/${_room}/*.cc)
  foreach(_file IN LISTS _files)
    math(EXPR _files_read "${_files_read} + 1")
    string(REPLACE "/" ";" _parts ${_file})
    list(LENGTH _parts _depth)
    set(_subroom "")
    if(_room STREQUAL "controller" AND _depth GREATER 2)
      list(GET _parts 1 _subroom)
    endif()
    file(STRINGS ${SOURCE_DIR}/${_file} _lines REGEX "^[ \t]*#[ \t]*include")
    foreach(_line IN LISTS _lines)
      set(_why "")
      if(_line MATCHES "#[ \t]*include[ \t]*\"([a-z_]+)/([^\"]*)\"")
        set(_to_room ${CMAKE_MATCH_1})
        set(_to "${CMAKE_MATCH_1}/${CMAKE_MATCH_2}")
        if(NOT _to_room IN_LIST _may_${_room})
          list(JOIN _may_${_room} "/, " _allowed)
          set(_why "${_room}/ may include only ${_allowed}/")
          if(_room STREQUAL "controller" AND (_to_room STREQUAL "sim" OR
                                              _to_room STREQUAL "teacher_bot"))
            if(_subroom IN_LIST _wiring OR "${_file}:${_to}" IN_LIST _exceptions)
              set(_why "")
            else()
              set(_why "controller/ sees sim/ and teacher_bot/ only from study/ and cli/")
            endif()
          endif()
        elseif(_to MATCHES "^controller/cli/" AND NOT _subroom STREQUAL "cli")
          set(_why "controller/cli/ is the top: nothing else includes it")
        elseif(_to MATCHES "^controller/study/" AND NOT _subroom MATCHES "^(study|cli|regress)$")
          set(_why "controller/study/ is included only by cli/ and regress/")
        endif()
      elseif(_line MATCHES "#[ \t]*include[ \t]*<(opencv2/[^>]*)>")
        if(NOT _room STREQUAL "reports")
          set(_why "OpenCV only in reports/")
        endif()
      elseif(_line MATCHES "#[ \t]*include[ \t]*<((btBullet|Bullet|LinearMath)[^>]*)>")
        if(NOT _room STREQUAL "sim")
          set(_why "Bullet only in sim/")
        endif()
      endif()
      if(_why)
        string(STRIP "${_line}" _line)
        list(APPEND _violations "${_file}: ${_line}: ${_why}")
      endif()
    endforeach()
  endforeach()
endforeach()

if(_files_read EQUAL 0)
  message(FATAL_ERROR "include_direction: no source files under ${SOURCE_DIR}")
endif()
list(LENGTH _violations _count)
if(_count GREATER 0)
  list(JOIN _violations "\n  " _text)
  message(FATAL_ERROR "include_direction: ${_count} include(s) against the arrows of "
                      "docs/architecture.md:\n  ${_text}")
endif()
message(STATUS "include_direction: ${_files_read} files, every include runs the right way")
