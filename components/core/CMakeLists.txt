# The ground floor: vocabulary every library shares, below all of them (tools/include_layers checks
# that nothing here includes another folder of the project). Config, invariants, the 2-D grid and its
# cell values, the depth frame's byte encodings, missions and their file formats.

# ---- strict YAML configuration (detour_config); demand.hpp and grid2d.hpp are header-only ----
add_library(detour_config config.cpp)
target_include_directories(detour_config PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_config PUBLIC yaml-cpp)
detour_test(config_test SOURCES config_test.cpp LIBS detour_config)

# ---- the depth frame's byte encodings, for the simulator, the mapper and detour-inspect ----
add_library(detour_depth_codec depth_codec.cpp)
target_include_directories(detour_depth_codec PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_depth_codec PRIVATE zstd::zstd)
detour_test(depth_codec_test SOURCES depth_codec_test.cpp LIBS detour_depth_codec)

# ---- missions (detour_mission): waypoints, surveys; geo, qgc_plan: GeographicLib's LocalCartesian
# frames, QGroundControl .plan files in and out ----
find_package(nlohmann_json 3 REQUIRED)
find_library(DETOUR_GEOGRAPHICLIB NAMES Geographic GeographicLib REQUIRED)
add_library(detour_mission mission.cpp geo.cpp qgc_plan.cpp)
target_include_directories(detour_mission PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_mission PUBLIC Eigen3::Eigen detour_config PRIVATE nlohmann_json::nlohmann_json ${DETOUR_GEOGRAPHICLIB})
detour_test(mission_test SOURCES mission_test.cpp LIBS detour_mission)
detour_test(qgc_plan_test SOURCES qgc_plan_test.cpp LIBS detour_mission)
