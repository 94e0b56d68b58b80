# supervisor: targets are added here as the part grows.

# ---- inspect: detour-inspect (log/live channel statistics, messages as JSON/text/CSV) ----
add_library(detour_inspect inspect.cpp)
target_include_directories(detour_inspect PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_inspect PUBLIC detour_record_stream detour_bus PRIVATE detour_depth_codec)
# MCAP: a small writer against the spec, and the conversion to Foxglove's JSON topics (also the live view's).
find_package(nlohmann_json 3 REQUIRED)
add_library(detour_mcap mcap_writer.cpp mcap_export.cpp)
target_include_directories(detour_mcap PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_mcap PUBLIC detour_inspect detour_sim_world detour_config PRIVATE detour_depth_codec nlohmann_json::nlohmann_json)
target_compile_options(detour_mcap PRIVATE -fno-strict-aliasing)
# flight maps as planner benchmark problems (detour-inspect problems)
add_library(detour_flight_problems flight_problems.cpp)
target_include_directories(detour_flight_problems PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_flight_problems PUBLIC detour_inspect detour_planner)
target_compile_options(detour_flight_problems PRIVATE -fno-strict-aliasing)
# detour-inspect's command line (its main, components/inspect_main.cpp, gives --live the LCM transport)
add_library(detour_inspect_cli inspect_cli.cpp)
target_include_directories(detour_inspect_cli PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_inspect_cli PUBLIC detour_bus PRIVATE detour_inspect detour_mcap detour_flight_problems)
# detour-view: the live Foxglove WebSocket bridge (websocketpp on standalone asio, both header-only).
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(detour_ws_server ws_server.cpp)
target_include_directories(detour_ws_server PUBLIC ${DETOUR_SOURCE_DIR} SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_link_libraries(detour_ws_server PRIVATE Threads::Threads)
set_target_properties(detour_ws_server PROPERTIES CXX_STANDARD 17)  # websocketpp 0.8.2 is not C++20 code
# the bridge itself (its main, components/view_main.cpp, gives it the LCM transport)
add_library(detour_view view.cpp)
target_include_directories(detour_view PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_view PUBLIC detour_bus PRIVATE detour_ws_server detour_mcap nlohmann_json::nlohmann_json)
detour_test(mcap_export_test SOURCES mcap_export_test.cpp LIBS detour_mcap detour_depth_codec nlohmann_json::nlohmann_json LABELS unit)
if(TARGET mcap_export_test)
  add_dependencies(mcap_export_test detour-inspect)
  target_compile_definitions(mcap_export_test PRIVATE DETOUR_INSPECT_EXE="$<TARGET_FILE:detour-inspect>")
endif()
detour_test(inspect_test SOURCES inspect_test.cpp LIBS detour_inspect detour_depth_codec LABELS unit)
detour_test(flight_problems_test SOURCES flight_problems_test.cpp LIBS detour_flight_problems LABELS unit)
foreach(t inspect_test flight_problems_test)
  if(TARGET ${t})
    add_dependencies(${t} detour-inspect)
    target_compile_definitions(${t} PRIVATE DETOUR_INSPECT_EXE="$<TARGET_FILE:detour-inspect>"
      DETOUR_SOURCE_DIR_FALLBACK="${DETOUR_SOURCE_DIR}")
  endif()
endforeach()
if(DETOUR_BUILD_BENCHMARKS)
  add_executable(inspect_bench inspect_bench.cpp)
  target_link_libraries(inspect_bench PRIVATE detour_inspect)
endif()

# ---- replay through components (detour_replay): channel ownership, fingerprint check, replay diff ----
add_library(detour_replay replay.cpp)
target_include_directories(detour_replay PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_replay PUBLIC detour_inspect detour_record_stream)
target_compile_options(detour_replay PRIVATE -fno-strict-aliasing)
detour_test(replay_test SOURCES replay_test.cpp LIBS detour_replay LABELS unit)

# ---- run metrics, plots and reports (detour_metrics), detour-report ----
add_library(detour_metrics metrics.cpp plots.cpp report.cpp coverage.cpp geotags.cpp)
target_include_directories(detour_metrics PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_metrics PUBLIC detour_record_stream detour_bus detour_config detour_sim_world detour_master Eigen3::Eigen
  PRIVATE ${OpenCV_LIBS})
# lcm-gen's double/float coders pun through int64_t*; with strict aliasing GCC -O2 keeps the
# zero-initialised doubles (every decoded position read 0). Needed wherever messages are coded.
target_compile_options(detour_metrics PUBLIC -fno-strict-aliasing)
add_executable(detour-report report_main.cpp)
target_link_libraries(detour-report PRIVATE detour_metrics detour_sweep)
detour_test(metrics_test SOURCES metrics_test.cpp synthetic_run.cpp LIBS detour_metrics)
detour_test(plots_test SOURCES plots_test.cpp synthetic_run.cpp LIBS detour_metrics ${OpenCV_LIBS})
detour_test(report_test SOURCES report_test.cpp synthetic_run.cpp LIBS detour_metrics)
detour_test(coverage_test SOURCES coverage_test.cpp synthetic_run.cpp LIBS detour_metrics)
if(DETOUR_BUILD_BENCHMARKS)
  add_executable(metrics_bench metrics_bench.cpp synthetic_run.cpp)
  target_link_libraries(metrics_bench PRIVATE detour_metrics)
  target_compile_definitions(metrics_bench PRIVATE DETOUR_BENCH_DEFAULT_OUT="${CMAKE_BINARY_DIR}/bench/metrics.json")
endif()

# ---- supervisor: runs and sweeps (detour_sweep), detour-supervisor ----
# (run_route: the shortest safe route of a run report, from detour_worlds below.)
add_library(detour_sweep sweep.cpp run_route.cpp)
target_include_directories(detour_sweep PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_sweep PUBLIC detour_metrics detour_child_process detour_worlds detour_master)
target_compile_definitions(detour_sweep PRIVATE DETOUR_SOURCE_DIR="${DETOUR_SOURCE_DIR}")
detour_test(sweep_test SOURCES sweep_test.cpp synthetic_run.cpp LIBS detour_sweep)

# ---- fault injection schedule and figures (detour_faults) ----
# (and the supervisor's kill rule, liveness: silence, or no progress while inputs arrive)
add_library(detour_faults faults.cpp liveness.cpp)
target_include_directories(detour_faults PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_faults PUBLIC detour_config detour_channels)
detour_test(liveness_test SOURCES liveness_test.cpp LIBS detour_faults)

# ---- generated worlds and the shortest safe route (detour_worlds), detour-worlds ----
add_library(detour_worlds safe_route.cpp world_gen.cpp)
target_include_directories(detour_worlds PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_worlds PUBLIC detour_planner detour_master detour_sim_world detour_config
  PRIVATE detour_metrics ${OpenCV_LIBS})
add_executable(detour-worlds worlds_main.cpp)
target_link_libraries(detour-worlds PRIVATE detour_worlds)
detour_test(safe_route_test SOURCES safe_route_test.cpp LIBS detour_worlds)
detour_test(world_gen_test SOURCES world_gen_test.cpp LIBS detour_worlds)
target_compile_definitions(detour-worlds PRIVATE DETOUR_SOURCE_DIR="${DETOUR_SOURCE_DIR}")

# ---- child processes: spawn in a process group, wait with a timeout, stop with escalation ----
add_library(detour_child_process child_process.cpp)
target_include_directories(detour_child_process PUBLIC ${DETOUR_SOURCE_DIR})

# ---- the phases of a run and of its child processes (no processes, no bus: tested in-process) ----
add_library(detour_run_phases run_phases.cpp)
target_include_directories(detour_run_phases PUBLIC ${DETOUR_SOURCE_DIR})
detour_test(run_phases_test SOURCES run_phases_test.cpp LIBS detour_run_phases)

# ---- one supervised run, the fault suite, the replay player (detour_supervisor) ----
# (components/supervisor_main.cpp, detour-supervisor, is the thin shell over them.)
add_library(detour_supervisor run.cpp run_manifest.cpp fault_suite.cpp replay_player.cpp)
target_include_directories(detour_supervisor PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_supervisor PUBLIC detour_run_phases detour_scenario detour_bus detour_child_process detour_sweep detour_inspect detour_replay
  detour_mcap detour_metrics detour_faults detour_sim detour_mapper detour_planner detour_master)
target_compile_definitions(detour_supervisor PRIVATE DETOUR_SOURCE_DIR="${DETOUR_SOURCE_DIR}")
detour_test(fault_pool_test SOURCES fault_pool_test.cpp LIBS detour_supervisor)
