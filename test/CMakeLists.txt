# Integration tests: several real processes on a real bus, each test case in its own network namespace.
add_executable(bus-probe bus_probe.cpp)
target_link_libraries(bus-probe PRIVATE detour_runtime)

detour_test(bus_test SOURCES bus_test.cpp LIBS detour_runtime ISOLATED LABELS integration TIMEOUT 60)
if(TARGET bus_test)
  add_dependencies(bus_test bus-probe)
endif()
