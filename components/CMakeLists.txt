# The component runtime (bus, clock, heartbeat, lockstep, process main) and one thin main per process;
# core/ is the ground floor below every library (config, grid, mission, depth codec).
add_subdirectory(core)

# The bus on the Transport interface, and the in-memory transport: what the process nodes and their
# in-process tests use. The LCM transport and the process runtime sit on top.
add_library(detour_bus bus.cpp transport.cpp lockstep.cpp loop.cpp)
target_include_directories(detour_bus PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_bus PUBLIC detour_lcmtypes detour_record_stream Threads::Threads)
detour_test(transport_test SOURCES transport_test.cpp LIBS detour_bus)

# A process's arguments and its scenario document (no LCM: the supervisor's libraries read them too).
add_library(detour_scenario scenario.cpp)
target_include_directories(detour_scenario PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_scenario PUBLIC detour_bus detour_config)

add_library(detour_runtime lcm_transport.cpp runtime.cpp)
target_include_directories(detour_runtime PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_runtime PUBLIC detour_bus detour_scenario detour_config detour_lcmtypes lcm::lcm Threads::Threads)
detour_test(clock_test SOURCES clock_test.cpp LIBS detour_runtime)
detour_test(lockstep_test SOURCES lockstep_test.cpp LIBS detour_runtime)
detour_test(registry_test SOURCES registry_test.cpp LIBS detour_lcmtypes)
# The recorder (detour-recorder): every message into an LCM log, the lockstep acknowledgements.
add_library(detour_recorder recorder.cpp)
target_link_libraries(detour_recorder PUBLIC detour_runtime)

# ---- one thin main per process ----
add_executable(detour-sim sim_main.cpp)
target_link_libraries(detour-sim PRIVATE detour_runtime detour_sim_node)
add_executable(detour-planner planner_main.cpp)
target_link_libraries(detour-planner PRIVATE detour_runtime detour_planner_node)
add_executable(detour-mapper mapper_main.cpp)
target_link_libraries(detour-mapper PRIVATE detour_runtime detour_mapper_node)
add_executable(detour-master master_main.cpp)
target_link_libraries(detour-master PRIVATE detour_runtime detour_master_node)
add_executable(detour-recorder recorder_main.cpp)
target_link_libraries(detour-recorder PRIVATE detour_recorder)
add_executable(detour-supervisor supervisor_main.cpp)
target_link_libraries(detour-supervisor PRIVATE detour_supervisor detour_runtime)
add_dependencies(detour-supervisor detour-recorder)  # it starts detour-recorder for lockstep runs
# The programs of supervisor/ that open a live bus: detour-inspect (--live) and detour-view.
add_executable(detour-inspect inspect_main.cpp)
target_link_libraries(detour-inspect PRIVATE detour_inspect_cli detour_runtime)
add_executable(detour-view view_main.cpp)
target_link_libraries(detour-view PRIVATE detour_view detour_runtime)
