# The component runtime (config, bus, clock, heartbeat, process main) and one thin main per process.
add_library(detour_config config.cpp)
target_include_directories(detour_config PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_config PUBLIC yaml-cpp)

detour_test(config_test SOURCES config_test.cpp LIBS detour_config)
