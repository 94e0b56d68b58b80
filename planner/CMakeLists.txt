# planner: targets are added here as the part grows.

# ---- detour_planner: RRT*, segment checks on the grid, exact optimum, benchmark worlds ----
add_library(detour_planner rrt_star.cpp path_check.cpp optimum.cpp planner_problems.cpp visibility.cpp)
target_include_directories(detour_planner PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_planner PUBLIC Eigen3::Eigen detour_config)

detour_test(planner_test SOURCES rrt_star_test.cpp path_check_test.cpp optimum_test.cpp visibility_test.cpp
  planner_problems_test.cpp LIBS detour_planner)

if(DETOUR_BUILD_BENCHMARKS)
  # OMPL_LIBRARIES also lists boost's unversioned .so names, which only boost's -dev packages
  # install; libompl.so (its first entry) already pulls them in, so link that alone.
  list(GET OMPL_LIBRARIES 0 DETOUR_OMPL_LIBRARY)
  add_executable(planner_bench planner_bench.cpp)
  target_include_directories(planner_bench PRIVATE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(planner_bench PRIVATE detour_planner ${DETOUR_OMPL_LIBRARY})
  target_compile_definitions(planner_bench PRIVATE DETOUR_SOURCE_DIR_DEFAULT="${DETOUR_SOURCE_DIR}")
endif()
if(TARGET planner_test)
  target_compile_definitions(planner_test PRIVATE DETOUR_SOURCE_DIR_DEFAULT="${DETOUR_SOURCE_DIR}")
endif()

# The planner process's policy on the bus (no LCM transport: its test runs on the in-memory one).
add_library(detour_planner_node planner_node.cpp)
target_link_libraries(detour_planner_node PUBLIC detour_planner detour_bus)
detour_test(planner_node_test SOURCES planner_node_test.cpp LIBS detour_planner_node)

# ---- the master (detour_master): planner/master/ ----
add_subdirectory(master)
