# net: the DDS bridge (Cyclone DDS C API + idlc) and its clients. ROS 2 message layouts in idl/.
find_package(CycloneDDS REQUIRED)

set(HRISIM_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/idl)
idlc_generate(TARGET hrisim_msgs
  FILES idl/Time.idl idl/Header.idl idl/Geometry.idl idl/JointState.idl idl/HrisimMsgs.idl
        idl/String.idl idl/ControllerMsgs.idl
  INCLUDES ${HRISIM_IDL_DIR}
  DEFAULT_EXTENSIBILITY final)

# The generated C code compiled once, as C, without our warning set (it is not our code).
get_target_property(_hrisim_msgs_sources hrisim_msgs INTERFACE_SOURCES)
list(FILTER _hrisim_msgs_sources INCLUDE REGEX "\\.c$")
add_library(hrisim_msgs_types STATIC ${_hrisim_msgs_sources})
add_dependencies(hrisim_msgs_types hrisim_msgs_generate)
set_source_files_properties(${_hrisim_msgs_sources} PROPERTIES LANGUAGE C GENERATED TRUE)
target_include_directories(hrisim_msgs_types SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(hrisim_msgs_types PUBLIC CycloneDDS::ddsc)

add_library(hrisim_net_dds STATIC src/dds_bridge.cpp src/dds_client.cpp src/dds_samples.cpp
            src/external_law.cpp)
target_include_directories(hrisim_net_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrisim_net_dds PUBLIC hrisim_hri PRIVATE hrisim_msgs_types)
target_compile_options(hrisim_net_dds PRIVATE ${HRISIM_WARNINGS})

# Loopback-only Cyclone config for tests and CI (export CYCLONEDDS_URI=file://...).
set(HRISIM_CYCLONEDDS_LOOPBACK ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds-loopback.xml
    CACHE INTERNAL "Loopback-only Cyclone DDS config")

add_subdirectory(viewer)
