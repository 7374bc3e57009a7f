# config: YAML schema, parsing and validation of beamline definitions.
alignd_sources(config_sources ${CMAKE_CURRENT_SOURCE_DIR})
add_library(alignd_config STATIC ${config_sources})
alignd_target_defaults(alignd_config)
target_link_libraries(alignd_config PUBLIC alignd_core PRIVATE yaml-cpp)
