# render tests (EGL + llvmpipe; each test skips with the reason when no EGL display can be made).
find_package(libjpeg-turbo CONFIG REQUIRED)
hrisim_add_test(renderer_test renderer_test.cpp)
target_link_libraries(renderer_test PRIVATE hrisim_render hrisim_control libjpeg-turbo::turbojpeg)
target_compile_definitions(renderer_test PRIVATE
                           HRISIM_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-outputs")
hrisim_add_test(projection_test projection_test.cpp)
target_link_libraries(projection_test PRIVATE hrisim_render hrisim_control)
target_include_directories(projection_test PRIVATE ${PROJECT_SOURCE_DIR}/render/src)

# H.264 videos: written by VideoWriter / VideoRecorder, decoded by FFmpeg's own H.264 decoder.
hrisim_add_test(video_test video_test.cpp)
target_link_libraries(video_test PRIVATE hrisim_render hrisim_hri hrisim_control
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
