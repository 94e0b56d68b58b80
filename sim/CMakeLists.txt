# sim: targets are added here as the part grows.

# ---- world + depth camera (detour_sim_world) ----
add_library(detour_sim_world world.cpp camera.cpp raycast_exact.cpp raycast_bullet.cpp)
target_include_directories(detour_sim_world PUBLIC ${DETOUR_SOURCE_DIR} ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_compile_definitions(detour_sim_world PUBLIC ${BULLET_DEFINITIONS})
target_link_libraries(detour_sim_world PUBLIC detour_config Eigen3::Eigen BulletDynamics BulletCollision LinearMath
  Threads::Threads)
if(embree_FOUND)
  target_sources(detour_sim_world PRIVATE raycast_embree.cpp)
  target_compile_definitions(detour_sim_world PRIVATE DETOUR_HAVE_EMBREE=1)
  target_link_libraries(detour_sim_world PRIVATE embree)
endif()
detour_test(world_test SOURCES world_test.cpp LIBS detour_sim_world)
detour_test(camera_test SOURCES camera_test.cpp LIBS detour_sim_world)
if(DETOUR_BUILD_TESTS)
  target_compile_definitions(world_test PRIVATE DETOUR_SOURCE_DIR_FALLBACK="${DETOUR_SOURCE_DIR}")
  target_compile_definitions(camera_test PRIVATE DETOUR_SOURCE_DIR_FALLBACK="${DETOUR_SOURCE_DIR}")
endif()
if(DETOUR_BUILD_BENCHMARKS)
  add_executable(camera_bench camera_bench.cpp)
  target_link_libraries(camera_bench PRIVATE detour_sim_world)
  target_compile_definitions(camera_bench PRIVATE DETOUR_SOURCE_DIR_FALLBACK="${DETOUR_SOURCE_DIR}"
    DETOUR_BIN_DIR_FALLBACK="${CMAKE_BINARY_DIR}")
endif()

# ---- the PX4-like jerk-limited trajectory alone (Eigen only: the master's speed profile uses it too) ----
add_library(detour_sim_trajectory trajectory.cpp)
target_include_directories(detour_sim_trajectory PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_sim_trajectory PUBLIC Eigen3::Eigen)

# ---- vehicle: rigid body, PX4-like trajectory and position control (detour_sim_vehicle) ----
add_library(detour_sim_vehicle vehicle.cpp position_control.cpp)
target_include_directories(detour_sim_vehicle PUBLIC ${DETOUR_SOURCE_DIR} ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_compile_definitions(detour_sim_vehicle PUBLIC ${BULLET_DEFINITIONS})
target_link_libraries(detour_sim_vehicle PUBLIC detour_sim_trajectory detour_config Eigen3::Eigen BulletDynamics BulletCollision LinearMath)
detour_test(trajectory_test SOURCES trajectory_test.cpp LIBS detour_sim_vehicle)
detour_test(vehicle_test SOURCES vehicle_test.cpp LIBS detour_sim_vehicle)
if(DETOUR_BUILD_TESTS)
  target_compile_definitions(vehicle_test PRIVATE DETOUR_SOURCE_DIR_FALLBACK="${DETOUR_SOURCE_DIR}")
endif()
if(DETOUR_BUILD_BENCHMARKS)
  add_executable(vehicle_bench vehicle_bench.cpp)
  target_link_libraries(vehicle_bench PRIVATE detour_sim_vehicle)
endif()

# ---- the whole simulated flight (detour_sim) ----
add_library(detour_sim simulator.cpp)
target_link_libraries(detour_sim PUBLIC detour_sim_world detour_sim_vehicle)
detour_test(simulator_test SOURCES simulator_test.cpp LIBS detour_sim)

# The simulator process's policy (its pacing) on the bus; its test runs on the in-memory transport.
add_library(detour_sim_node sim_node.cpp)
target_link_libraries(detour_sim_node PUBLIC detour_sim detour_bus detour_config detour_mission detour_depth_codec)
detour_test(sim_node_test SOURCES sim_node_test.cpp LIBS detour_sim_node)
