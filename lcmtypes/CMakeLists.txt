# C++ (and, with Java, a jar for lcm-spy) generated from the .lcm files at build time.
file(GLOB LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(GEN_DIR ${CMAKE_BINARY_DIR}/lcmtypes)
set(GEN_HEADERS)
foreach(f ${LCM_FILES})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND GEN_HEADERS ${GEN_DIR}/detour/${n}.hpp)
endforeach()
add_custom_command(OUTPUT ${GEN_HEADERS}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${GEN_DIR} ${LCM_FILES}
  DEPENDS ${LCM_FILES} COMMENT "lcm-gen: C++ message types")
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The message registry (channels, enums, well-formedness walks, field visitors): lcm_registry.py.
set(REGISTRY_HEADERS ${GEN_DIR}/detour/channels.hpp ${GEN_DIR}/detour/registry.hpp)
add_custom_command(OUTPUT ${REGISTRY_HEADERS}
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_registry.py ${GEN_DIR} ${LCM_FILES}
  DEPENDS ${LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_registry.py
  COMMENT "message registry from the .lcm files")
# One JSON Schema per type (the MCAP export and the live view write messages as JSON).
# Foxglove's well-known schemas that the viewers draw come along (tools/foxglove/schemas/).
set(JSON_SCHEMA_HEADER ${GEN_DIR}/detour/lcm_json_schemas.hpp)
file(GLOB FOXGLOVE_SCHEMAS CONFIGURE_DEPENDS ${DETOUR_SOURCE_DIR}/tools/foxglove/schemas/*.json)
add_custom_command(OUTPUT ${JSON_SCHEMA_HEADER}
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_json_schema.py ${JSON_SCHEMA_HEADER} ${LCM_FILES}
    --foxglove ${FOXGLOVE_SCHEMAS}
  DEPENDS ${LCM_FILES} ${FOXGLOVE_SCHEMAS} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_json_schema.py
    ${CMAKE_CURRENT_SOURCE_DIR}/lcm_registry.py
  COMMENT "JSON Schemas of the message types and Foxglove's")
add_custom_target(detour_lcmtypes_gen DEPENDS ${GEN_HEADERS} ${JSON_SCHEMA_HEADER} ${REGISTRY_HEADERS})
# Channel names and the messages' enums (detour/channels.hpp) without LCM: for the libraries.
add_library(detour_channels INTERFACE)
add_dependencies(detour_channels detour_lcmtypes_gen)
target_include_directories(detour_channels SYSTEM INTERFACE ${GEN_DIR})
# The types and the registry (detour/registry.hpp includes lcmtypes/wire_walker.hpp). Header-only
# and without liblcm: lcm-gen's types include only <lcm/lcm_coretypes.h>, whose coders are all
# static inline functions; only the LCM transport and the recorder in components/ link lcm::lcm.
add_library(detour_lcmtypes INTERFACE)
target_include_directories(detour_lcmtypes INTERFACE ${DETOUR_SOURCE_DIR} ${LCM_INCLUDE_DIR})
target_link_libraries(detour_lcmtypes INTERFACE detour_channels)
# lcm-gen 1.3.1 type-puns double <-> int64 through pointer casts; without this GCC may optimise
# decoded doubles away (seen in Release: every decoded position read back as 0).
target_compile_options(detour_lcmtypes INTERFACE -fno-strict-aliasing)

# The record stream (record_stream.hpp): logs read and written in the LCM event-log format, events
# decoded through the registry; what the analysis code, the test logs and the benches use.
add_library(detour_record_stream record_stream.cpp)
target_link_libraries(detour_record_stream PUBLIC detour_lcmtypes)
detour_test(record_stream_test SOURCES record_stream_test.cpp LIBS detour_record_stream)

find_package(Java QUIET COMPONENTS Development)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND LCM_JAR)
  set(JAVA_DIR ${CMAKE_BINARY_DIR}/lcmtypes_java)
  set(TYPES_JAR ${CMAKE_BINARY_DIR}/share/detour_types.jar)
  add_custom_command(OUTPUT ${TYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${JAVA_DIR}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${JAVA_DIR}/src ${JAVA_DIR}/classes ${CMAKE_BINARY_DIR}/share
    COMMAND ${LCM_GEN} --java --jpath ${JAVA_DIR}/src ${LCM_FILES}
    COMMAND sh -c "${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${JAVA_DIR}/classes ${JAVA_DIR}/src/detour/*.java"
    COMMAND ${Java_JAR_EXECUTABLE} cf ${TYPES_JAR} -C ${JAVA_DIR}/classes .
    DEPENDS ${LCM_FILES} COMMENT "lcm-gen: Java types jar for lcm-spy")
  add_custom_target(detour_types_jar ALL DEPENDS ${TYPES_JAR})
endif()
