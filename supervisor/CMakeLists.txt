# supervisor: targets are added here as the part grows.

# ---- inspect: detour-inspect (log/live channel statistics, messages as JSON/text/CSV) ----
add_library(detour_inspect inspect.cpp)
target_include_directories(detour_inspect PUBLIC ${DETOUR_SOURCE_DIR})
target_link_libraries(detour_inspect PUBLIC detour_lcmtypes detour_runtime)
add_executable(detour-inspect inspect_main.cpp)
target_link_libraries(detour-inspect PRIVATE detour_inspect)
detour_test(inspect_test SOURCES inspect_test.cpp LIBS detour_inspect LABELS unit)
detour_test(inspect_live_test SOURCES inspect_live_test.cpp LIBS detour_inspect ISOLATED LABELS integration)
foreach(t inspect_test inspect_live_test)
  if(TARGET ${t})
    add_dependencies(${t} detour-inspect)
    target_compile_definitions(${t} PRIVATE DETOUR_INSPECT_EXE="$<TARGET_FILE:detour-inspect>"
      DETOUR_SOURCE_DIR_FALLBACK="${DETOUR_SOURCE_DIR}")
  endif()
endforeach()
