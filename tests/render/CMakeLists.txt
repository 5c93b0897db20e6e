# render tests (EGL + llvmpipe; each test skips with the reason when no EGL display can be made).
find_package(libjpeg-turbo CONFIG REQUIRED)
hrisim_add_test(renderer_test renderer_test.cpp renderer_picture_test.cpp)
target_link_libraries(renderer_test PRIVATE hrisim_render hrisim_scene_adapter hrisim_control
                      libjpeg-turbo::turbojpeg)
target_compile_definitions(renderer_test PRIVATE
                           HRISIM_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-outputs"
                           HRISIM_TESTS_DIR="${PROJECT_SOURCE_DIR}/tests")
hrisim_add_test(projection_test projection_test.cpp)
target_link_libraries(projection_test PRIVATE hrisim_render hrisim_control)
target_include_directories(projection_test PRIVATE ${PROJECT_SOURCE_DIR}/render/src)

# H.264 videos: written by VideoWriter / VideoRecorder, decoded by FFmpeg's own H.264 decoder.
hrisim_add_test(video_test video_test.cpp)
target_link_libraries(video_test PRIVATE hrisim_render hrisim_scene_adapter hrisim_hri hrisim_control
                      PkgConfig::HRISIM_FFMPEG)
target_compile_definitions(video_test PRIVATE
                           HRISIM_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-outputs")

# `hrisim run video_clip.yaml --video` plays in headless Chromium (the browser harness of
# tests/web/e2e: run_e2e.sh runs the script named relative to its folder; skipped, 77, without
# node, Chromium or EGL).
add_test(NAME video_browser_test
         COMMAND ${PROJECT_SOURCE_DIR}/tests/web/e2e/run_e2e.sh $<TARGET_FILE:hrisim>
                 ${PROJECT_SOURCE_DIR}/web_viewer ${CMAKE_BINARY_DIR}/test-outputs
                 ${CMAKE_BINARY_DIR}/web-e2e)
set_tests_properties(video_browser_test PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 ENVIRONMENT
                     "HRISIM_E2E_SCRIPT=../../render/video_browser_e2e.js")

# hri's snapshots and scenarios as the renderer's scenes (no GL).
hrisim_add_test(scene_adapter_test scene_adapter_test.cpp)
target_link_libraries(scene_adapter_test PRIVATE hrisim_scene_adapter)

# render/ knows nothing of hri, physics, net, app or the scene adapter: its sources include none of
# their headers (render_layering.cmake), and its targets link none of them (checked here, at
# configure time, through every hrisim_* library it links).
add_test(NAME render_layering_test
         COMMAND ${CMAKE_COMMAND} -DRENDER_DIR=${PROJECT_SOURCE_DIR}/render -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/render_layering.cmake)
set(_hrisim_render_links hrisim_render)
set(_hrisim_render_seen "")
while(_hrisim_render_links)
  list(POP_FRONT _hrisim_render_links _lib)
  if(_lib IN_LIST _hrisim_render_seen OR NOT TARGET ${_lib})
    continue()
  endif()
  list(APPEND _hrisim_render_seen ${_lib})
  if(_lib MATCHES "^hrisim_(hri|physics|net|app|scene_adapter)")
    message(FATAL_ERROR "hrisim_render links ${_lib}: render/ must not depend on it")
  endif()
  foreach(_property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(_more ${_lib} ${_property})
    if(_more)
      list(FILTER _more INCLUDE REGEX "^hrisim_")
      list(APPEND _hrisim_render_links ${_more})
    endif()
  endforeach()
endwhile()
