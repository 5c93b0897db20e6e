# render_layering_test: render/ draws the scene its caller fills and knows nothing of hri, the
# physics world, the viewer or the command. Fails (naming the file and the line) when a source or
# header under render/ includes a header of hri, physics, net, app or the scene adapter, or
# names a type only those define. Run: cmake -DRENDER_DIR=<render/> -P render_layering.cmake
if(NOT RENDER_DIR OR NOT IS_DIRECTORY "${RENDER_DIR}")
  message(FATAL_ERROR "RENDER_DIR: '${RENDER_DIR}' is not a folder")
endif()
file(GLOB_RECURSE sources "${RENDER_DIR}/*.h" "${RENDER_DIR}/*.cpp" "${RENDER_DIR}/*.txt")
list(LENGTH sources count)
if(count LESS 10)
  message(FATAL_ERROR "only ${count} files under ${RENDER_DIR}: not the renderer's folder")
endif()
# An #include of another module's header (by its include path or a relative path into it), a
# link to its target, or a type of hri's.
set(forbidden
    "#[ \t]*include[ \t]*[<\"][^>\"]*(hrisim/(hri|physics|net|app|scene_adapter)/|\\.\\./)"
    "hrisim_(hri|physics|net|app|scene_adapter)"
    "hri::|physics::|LiveSession|Snapshot|Scenario")
set(failures "")
foreach(file IN LISTS sources)
  file(STRINGS "${file}" lines)
  set(number 0)
  foreach(line IN LISTS lines)
    math(EXPR number "${number} + 1")
    foreach(pattern IN LISTS forbidden)
      if(line MATCHES "${pattern}")
        string(APPEND failures "\n  ${file}:${number}: ${line}")
      endif()
    endforeach()
  endforeach()
endforeach()
if(failures)
  message(FATAL_ERROR "render/ reaches beyond control, mesh and view:${failures}")
endif()
message(STATUS "render_layering: ${count} files under ${RENDER_DIR}, no include of hri, physics, "
               "net, app or the scene adapter")
