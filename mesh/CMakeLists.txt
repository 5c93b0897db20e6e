# mesh: the one reader of mesh files (assimp), for the Bullet world's convex hulls and the
# renderer's triangles. Eigen and assimp only.
find_package(assimp REQUIRED)

add_library(hrisim_mesh STATIC src/mesh_file.cpp)
target_include_directories(hrisim_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrisim_mesh PUBLIC Eigen3::Eigen PRIVATE assimp::assimp)
target_compile_options(hrisim_mesh PRIVATE ${HRISIM_WARNINGS})
