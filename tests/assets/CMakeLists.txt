# The robot description and meshes in assets/: the URDF parses, meshes load, inertias are physical.
hrisim_add_test(assets_test assets_test.cpp)
target_link_libraries(assets_test PRIVATE urdfdom::urdfdom_model assimp::assimp Eigen3::Eigen)
# The direct OBJ reading of mesh/ against assimp's.
hrisim_add_test(mesh_file_test mesh_file_test.cpp)
target_link_libraries(mesh_file_test PRIVATE hrisim_mesh)
