# render tests (EGL + llvmpipe; each test skips with the reason when no EGL display can be made).
find_package(libjpeg-turbo CONFIG REQUIRED)
hrisim_add_test(renderer_test renderer_test.cpp)
target_link_libraries(renderer_test PRIVATE hrisim_render hrisim_control libjpeg-turbo::turbojpeg)
target_compile_definitions(renderer_test PRIVATE
                           HRISIM_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-outputs")
hrisim_add_test(projection_test projection_test.cpp)
target_link_libraries(projection_test PRIVATE hrisim_render hrisim_control)
target_include_directories(projection_test PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
