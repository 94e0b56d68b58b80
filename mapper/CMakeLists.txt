# mapper: OctoMap band integration, PROJECTED_MAP, LOCAL_MAP (no LCM here; components/ wraps it).

# (The depth frame's byte encodings, detour_depth_codec, are in components/core/.)

add_library(detour_mapper
  band_integrator.cpp
  depth_frame.cpp
  local_map.cpp
  mapper.cpp
  projected_map.cpp)
target_include_directories(detour_mapper PUBLIC ${DETOUR_SOURCE_DIR} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(detour_mapper PUBLIC ${OCTOMAP_LIBRARIES} Eigen3::Eigen detour_config detour_depth_codec)

# Analytic box worlds and the OctoMap peer, for the tests and the benchmark.
add_library(detour_mapper_synthetic synthetic_scene.cpp)
target_link_libraries(detour_mapper_synthetic PUBLIC detour_mapper)

# The mapper process's policy on the bus (no LCM transport: its test runs on the in-memory one).
add_library(detour_mapper_node mapper_node.cpp)
target_link_libraries(detour_mapper_node PUBLIC detour_mapper detour_bus detour_depth_codec)
detour_test(mapper_node_test SOURCES mapper_node_test.cpp LIBS detour_mapper_node detour_mapper_synthetic)

detour_test(mapper_test
  SOURCES mapper_test.cpp band_integrator_test.cpp local_map_test.cpp
  LIBS detour_mapper detour_mapper_synthetic)

if(DETOUR_BUILD_BENCHMARKS)
  add_executable(mapper_bench mapper_bench.cpp)
  target_link_libraries(mapper_bench PRIVATE detour_mapper detour_mapper_synthetic detour_record_stream ${OpenCV_LIBS})
endif()
