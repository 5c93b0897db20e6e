# render: the headless EGL renderer (scene -> FBO -> JPEG, picking), the H.264 video writer and the
# render service. It draws the Scene its caller fills (scene.h) and the robot of a
# RobotDescription; it knows nothing of Bullet, hri or the viewer (no link to them, so their
# headers cannot be found from here; tests/render checks the sources and the links too).
# libEGL is loaded at run time (dlopen), GL entry points through eglGetProcAddress: a binary linked
# with -lEGL dies before main when libEGL.so.1 is absent, and `hrisim demo` must still run without
# pictures then. The OpenGL/EGL packages are found for their headers only.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(libjpeg-turbo CONFIG REQUIRED)
# H.264 videos (video.h): FFmpeg's libraries, found with pkg-config, for the module hrisim_h264
# below; GLOBAL so that the tests can decode what the writer wrote.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HRISIM_FFMPEG REQUIRED IMPORTED_TARGET GLOBAL libavcodec libavformat libswscale
                  libavutil)

file(GLOB HRISIM_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrisim_render STATIC ${HRISIM_RENDER_SOURCES})
target_include_directories(hrisim_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hrisim_render SYSTEM PRIVATE
                           $<TARGET_PROPERTY:OpenGL::EGL,INTERFACE_INCLUDE_DIRECTORIES>
                           $<TARGET_PROPERTY:OpenGL::OpenGL,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(hrisim_render
  PUBLIC hrisim_control hrisim_view Eigen3::Eigen
  PRIVATE hrisim_mesh libjpeg-turbo::turbojpeg ${CMAKE_DL_LIBS})
target_compile_options(hrisim_render PRIVATE ${HRISIM_WARNINGS})

# The H.264 encoder (render/h264/), FFmpeg's libraries with it (134 of the 153 libraries hrisim
# would load otherwise): a module beside the hrisim binary that video_writer.cpp loads with dlopen
# on the first video, so every other command starts without them.
add_library(hrisim_h264 MODULE ${CMAKE_CURRENT_SOURCE_DIR}/h264/ffmpeg_encoder.cpp)
set_target_properties(hrisim_h264 PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY
                                                       ${CMAKE_BINARY_DIR}/bin)
target_include_directories(hrisim_h264 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hrisim_h264 PRIVATE PkgConfig::HRISIM_FFMPEG)
target_compile_options(hrisim_h264 PRIVATE ${HRISIM_WARNINGS})
add_dependencies(hrisim_render hrisim_h264)
target_compile_definitions(hrisim_render PRIVATE
                           HRISIM_H264_MODULE="$<TARGET_FILE:hrisim_h264>")
