# facetrack_include_prefix(<folder>): <build>/include/facetrack/<folder> points
# at the source folder, so that every file includes the project's headers as
# <facetrack/<folder>/x.h>, in the tree exactly as an embedder does installed.
function(facetrack_include_prefix folder)
  file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/include/facetrack")
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${folder}" "${PROJECT_BINARY_DIR}/include/facetrack/${folder}" SYMBOLIC)
endfunction()

# facetrack_library(NAME <short> SOURCES ... HEADERS ...)
# One library per source folder: target facetrack_<short>, alias
# facetrack::<short>, exported as facetrack::<short>, headers installed under
# include/facetrack/<short>/.
function(facetrack_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;HEADERS" ${ARGN})
  set(target facetrack_${ARG_NAME})
  facetrack_include_prefix(${ARG_NAME})
  add_library(${target} ${ARG_SOURCES} ${ARG_HEADERS})
  add_library(facetrack::${ARG_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  facetrack_warnings(${target})
  install(TARGETS ${target} EXPORT facetrackTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${ARG_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/facetrack/${ARG_NAME})
endfunction()

function(facetrack_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  endif()
endfunction()
