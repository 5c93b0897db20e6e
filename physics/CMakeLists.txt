# physics: the Bullet world (btMultiBody arm from the robot description, table, obstacles, contacts,
# friction).
find_package(PkgConfig REQUIRED)
# bullet-float64: the double-precision build (find_package(Bullet) finds the float32 one).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

file(GLOB HRISIM_PHYSICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrisim_physics STATIC ${HRISIM_PHYSICS_SOURCES})
target_include_directories(hrisim_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hrisim_physics SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_compile_definitions(hrisim_physics PRIVATE BT_USE_DOUBLE_PRECISION)
target_link_libraries(hrisim_physics
  PUBLIC hrisim_control
  PRIVATE PkgConfig::BULLET hrisim_mesh)
target_compile_options(hrisim_physics PRIVATE ${HRISIM_WARNINGS})
