# view: the orbit camera of the pictures, its default view and its limits, and the picture sizes
# (header only, Eigen): the renderer draws with it, the viewer clamps the page's camera with it.
add_library(hrisim_view INTERFACE)
target_include_directories(hrisim_view INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrisim_view INTERFACE Eigen3::Eigen)
