# scene_adapter: hri's snapshots and scenarios as the renderer's scenes. The one place where the
# renderer (which knows nothing of hri) and a session meet; app and the render tests use it.
add_library(hrisim_scene_adapter STATIC src/render_scene.cpp)
target_include_directories(hrisim_scene_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrisim_scene_adapter PUBLIC hrisim_hri hrisim_render)
target_compile_options(hrisim_scene_adapter PRIVATE ${HRISIM_WARNINGS})
