# The mission master (detour_master): the master's decision logic, path smoothing by skipping nodes,
# the speed profile along the way ahead, refly of missed photos. Missions themselves are vocabulary
# (components/core/mission.*, detour_mission).
add_library(detour_master master.cpp path_smoothing.cpp speed_profile.cpp refly.cpp)
target_include_directories(detour_master PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_master PUBLIC Eigen3::Eigen detour_config detour_mission detour_sim_trajectory detour_channels)
detour_test(master_test SOURCES master_test.cpp LIBS detour_master)
detour_test(refly_test SOURCES refly_test.cpp LIBS detour_master)
detour_test(speed_profile_test SOURCES speed_profile_test.cpp LIBS detour_master)
if(DETOUR_BUILD_BENCHMARKS)
  add_executable(master_bench master_bench.cpp)
  target_link_libraries(master_bench PRIVATE detour_master)
endif()

# The master process's policy on the bus (no LCM transport: its test runs on the in-memory one).
add_library(detour_master_node master_node.cpp)
target_link_libraries(detour_master_node PUBLIC detour_master detour_bus detour_mission)
detour_test(master_node_test SOURCES master_node_test.cpp LIBS detour_master_node)
