# physics: the Bullet world against our own model (dynamics, gravity, pushes, contacts, friction).
hrisim_add_test(physics_test physics_test.cpp)
target_link_libraries(physics_test PRIVATE hrisim_physics)
target_compile_definitions(physics_test PRIVATE HRISIM_TESTS_DIR="${PROJECT_SOURCE_DIR}/tests")

# The lock-free block pool Bullet's allocations come from.
hrisim_add_test(block_pool_test block_pool_test.cpp)
target_link_libraries(block_pool_test PRIVATE hrisim_physics)
