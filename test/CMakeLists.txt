# Integration tests: several real processes on a real bus, each test case in its own network namespace.
add_executable(bus-probe bus_probe.cpp)
target_link_libraries(bus-probe PRIVATE detour_runtime)

detour_test(bus_test SOURCES bus_test.cpp LIBS detour_runtime ISOLATED LABELS integration TIMEOUT 60)
if(TARGET bus_test)
  add_dependencies(bus_test bus-probe)
endif()

# Whole flights: the supervisor with every process, in the test's own namespace.
set(FLIGHT_DEPS detour-supervisor detour-sim detour-mapper detour-planner detour-master)
detour_test(e2e_test SOURCES e2e_test.cpp LIBS detour_runtime yaml-cpp ISOLATED SERIAL LABELS e2e TIMEOUT 450)
if(TARGET e2e_test)
  add_dependencies(e2e_test ${FLIGHT_DEPS})
endif()
detour_test(supervisor_test SOURCES supervisor_test.cpp LIBS detour_runtime yaml-cpp ISOLATED SERIAL LABELS integration TIMEOUT 450)
if(TARGET supervisor_test)
  add_dependencies(supervisor_test ${FLIGHT_DEPS})
endif()
