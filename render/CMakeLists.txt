# render: the headless EGL renderer (snapshot -> FBO -> JPEG, picking) and the render service of a
# live session. Knows nothing of Bullet.
# libEGL is loaded at run time (dlopen), GL entry points through eglGetProcAddress: a binary linked
# with -lEGL dies before main when libEGL.so.1 is absent, and `hrisim demo` must still run without
# pictures then. The OpenGL/EGL packages are found for their headers only.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(libjpeg-turbo CONFIG REQUIRED)
find_package(assimp REQUIRED)
# H.264 videos (video.h): FFmpeg's libraries, found with pkg-config; GLOBAL so that the tests can
# decode what the writer wrote.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HRISIM_FFMPEG REQUIRED IMPORTED_TARGET GLOBAL libavcodec libavformat libswscale
                  libavutil)

# The orbit camera and its default view (header only): the viewer starts from it without linking
# the renderer.
add_library(hrisim_render_camera INTERFACE)
target_include_directories(hrisim_render_camera INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrisim_render_camera INTERFACE Eigen3::Eigen)

file(GLOB HRISIM_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrisim_render STATIC ${HRISIM_RENDER_SOURCES})
target_include_directories(hrisim_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hrisim_render SYSTEM PRIVATE
                           $<TARGET_PROPERTY:OpenGL::EGL,INTERFACE_INCLUDE_DIRECTORIES>
                           $<TARGET_PROPERTY:OpenGL::OpenGL,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(hrisim_render
  PUBLIC hrisim_hri hrisim_render_camera Eigen3::Eigen
  PRIVATE libjpeg-turbo::turbojpeg assimp::assimp urdfdom::urdfdom_model PkgConfig::HRISIM_FFMPEG
          ${CMAKE_DL_LIBS})
target_compile_options(hrisim_render PRIVATE ${HRISIM_WARNINGS})
