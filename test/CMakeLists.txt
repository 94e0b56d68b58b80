# Integration tests: several real processes on a real bus, each test case in its own network namespace.
add_executable(bus-probe bus_probe.cpp)
target_link_libraries(bus-probe PRIVATE detour_runtime)

detour_test(bus_test SOURCES bus_test.cpp LIBS detour_child_process detour_runtime ISOLATED LABELS integration TIMEOUT 60)
if(TARGET bus_test)
  add_dependencies(bus_test bus-probe)
endif()

# Bad values in the component executables' configuration: reported before the bus is opened.
detour_test(config_errors_test SOURCES config_errors_test.cpp LIBS detour_child_process detour_runtime LABELS integration TIMEOUT 60)
if(TARGET config_errors_test)
  add_dependencies(config_errors_test detour-sim detour-mapper detour-planner detour-master)
endif()

# Whole flights: the supervisor with every process, in the test's own namespace.
set(FLIGHT_DEPS detour-supervisor detour-sim detour-mapper detour-planner detour-master detour-recorder)
# World 1 at 4 m/s at real time (alone, as tools/run flies); the other paper cells and the generality
# flights in lockstep, which needs no free core and so runs beside other tests.
detour_test(e2e_test SOURCES e2e_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED SERIAL LABELS e2e TIMEOUT 450)
if(TARGET e2e_test)
  add_dependencies(e2e_test ${FLIGHT_DEPS})
endif()
detour_test(e2e_lockstep_test SOURCES e2e_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED LABELS e2e TIMEOUT 450)
if(TARGET e2e_lockstep_test)
  target_compile_definitions(e2e_lockstep_test PRIVATE DETOUR_E2E_LOCKSTEP)
  add_dependencies(e2e_lockstep_test ${FLIGHT_DEPS})
endif()
detour_test(e2e_generality_test SOURCES e2e_generality_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED LABELS e2e
            TIMEOUT 450)
if(TARGET e2e_generality_test)
  add_dependencies(e2e_generality_test ${FLIGHT_DEPS} detour-worlds)
endif()
detour_test(supervisor_test SOURCES supervisor_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED SERIAL LABELS integration TIMEOUT 450)
if(TARGET supervisor_test)
  add_dependencies(supervisor_test ${FLIGHT_DEPS})
endif()
detour_test(supervisor_files_test SOURCES supervisor_files_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED LABELS integration
            TIMEOUT 450)
if(TARGET supervisor_files_test)
  add_dependencies(supervisor_files_test ${FLIGHT_DEPS})
endif()

# Fault injection (supervisor/faults.*): the schedule and the figures, linked into detour-supervisor.
# (Defined here because supervisor/CMakeLists.txt belongs to another part; move it there when convenient.)
# Unit tests of the schedule and figures, then real flights with faults (a representative subset of
# tools/faults), the foreign-run-id publisher and a SIGKILLed supervisor.
detour_test(faults_test SOURCES faults_test.cpp LIBS detour_child_process detour_faults detour_runtime detour_master yaml-cpp ISOLATED SERIAL
  LABELS faults TIMEOUT 450)
if(TARGET faults_test)
  add_dependencies(faults_test ${FLIGHT_DEPS} bus-probe)
endif()
detour_test(sim_process_test SOURCES sim_process_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED SERIAL LABELS integration TIMEOUT 120)
if(TARGET sim_process_test)
  add_dependencies(sim_process_test detour-sim)
endif()
detour_test(planner_process_test SOURCES planner_process_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED LABELS integration TIMEOUT 60)
if(TARGET planner_process_test)
  add_dependencies(planner_process_test detour-planner)
endif()
# Replays every fuzz regression input and corpus file through the fuzz targets' bodies (g++ build).
detour_test(fuzz_regression_test SOURCES fuzz/fuzz_regression_test.cpp fuzz/fuzz_targets.cpp
  LIBS detour_runtime detour_inspect detour_depth_codec detour_sim_world detour_master detour_config)
# Lockstep flights (sim.lockstep): determinism under load, a slow mapper.
detour_test(lockstep_flight_test SOURCES lockstep_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED LABELS e2e
            TIMEOUT 600)
if(TARGET lockstep_flight_test)
  add_dependencies(lockstep_flight_test ${FLIGHT_DEPS})
endif()
# Sweeps through GNU parallel (two ssh "hosts") and a private single-node Slurm (skipped without slurm-wlm).
# Not SERIAL: lockstep runs with a 10 s heartbeat timeout, so other tests' load changes no outcome.
detour_test(sweep_engines_test SOURCES sweep_engines_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED LABELS integration
            TIMEOUT 450)
if(TARGET sweep_engines_test)
  add_dependencies(sweep_engines_test ${FLIGHT_DEPS})
endif()
# tools/replay (supervisor/replay_player.cpp): the short flight in lockstep with depth frames, replayed
# with the mapper re-run; the refusals (foreign fingerprints, no depth frames) on small made-up logs.
detour_test(replay_flight_test SOURCES replay_flight_test.cpp LIBS detour_child_process detour_runtime yaml-cpp ISOLATED LABELS integration
            TIMEOUT 400)
if(TARGET replay_flight_test)
  add_dependencies(replay_flight_test ${FLIGHT_DEPS})
endif()
# lcm-spy stays working (label gui): Xvfb, a short lockstep flight, tools/spy --join, window, types,
# screenshot (build/test-output/spy_gui/spy.png) and a non-empty channel table. About 50 s.
if(DETOUR_BUILD_TESTS)
  add_test(NAME spy_gui_test COMMAND ${DETOUR_SOURCE_DIR}/test/spy_gui_test.sh ${DETOUR_SOURCE_DIR} ${CMAKE_BINARY_DIR}
           ${CMAKE_BINARY_DIR}/test-output/spy_gui)
  set_tests_properties(spy_gui_test PROPERTIES LABELS gui TIMEOUT 240)
endif()

# The live tools on a real bus: detour-view's WebSocket bridge and detour-inspect --live.
find_package(nlohmann_json 3 REQUIRED)
detour_test(view_test SOURCES view_test.cpp LIBS detour_runtime detour_child_process nlohmann_json::nlohmann_json ISOLATED LABELS integration TIMEOUT 120)
if(TARGET view_test)
  add_dependencies(view_test detour-view)
  target_compile_definitions(view_test PRIVATE DETOUR_VIEW_EXE="$<TARGET_FILE:detour-view>")
endif()
detour_test(inspect_live_test SOURCES inspect_live_test.cpp LIBS detour_inspect detour_runtime ISOLATED LABELS integration)
if(TARGET inspect_live_test)
  add_dependencies(inspect_live_test detour-inspect)
  target_compile_definitions(inspect_live_test PRIVATE DETOUR_INSPECT_EXE="$<TARGET_FILE:detour-inspect>"
    DETOUR_SOURCE_DIR_FALLBACK="${DETOUR_SOURCE_DIR}")
endif()
