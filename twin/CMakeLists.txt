# twin: the simulated beamline, in-process physics plus its CA server front end.
alignd_sources(twin_sources ${CMAKE_CURRENT_SOURCE_DIR})
add_library(alignd_twin STATIC ${twin_sources})
alignd_target_defaults(alignd_twin)
target_link_libraries(alignd_twin PUBLIC alignd_core alignd_epics spdlog::spdlog)

add_executable(alignd-twin main.cpp)
alignd_target_defaults(alignd-twin)
target_link_libraries(alignd-twin PRIVATE alignd_twin)
install(TARGETS alignd-twin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
