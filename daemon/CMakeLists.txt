# daemon: the alignd executable (state machine, control PVs, journal, reports, subcommands).
# daemon/process: child processes, its own library so that the tests' Subprocess shares it
# without linking the daemon (tests/daemon/tests.cmake links it into the test support).
alignd_sources(process_sources ${CMAKE_CURRENT_SOURCE_DIR}/process)
add_library(alignd_process STATIC ${process_sources})
alignd_target_defaults(alignd_process)

alignd_sources(daemon_sources ${CMAKE_CURRENT_SOURCE_DIR})
list(FILTER daemon_sources EXCLUDE REGEX "/daemon/process/")
add_library(alignd_daemon STATIC ${daemon_sources})
alignd_target_defaults(alignd_daemon)
target_link_libraries(alignd_daemon PUBLIC alignd_process alignd_core alignd_epics alignd_config alignd_twin
                      spdlog::spdlog SQLite::SQLite3 PNG::PNG TIFF::TIFF)
target_compile_definitions(alignd_daemon PRIVATE ALIGND_VERSION="${PROJECT_VERSION}")

add_executable(alignd main.cpp)
alignd_target_defaults(alignd)
target_link_libraries(alignd PRIVATE alignd_daemon)
install(TARGETS alignd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# alignd demo finds the example configurations in the source tree (a build) or where the package
# installs them.
target_compile_definitions(alignd_daemon PRIVATE
  ALIGND_SOURCE_EXAMPLES="${PROJECT_SOURCE_DIR}/config/examples"
  ALIGND_INSTALLED_EXAMPLES="${CMAKE_INSTALL_FULL_DATADIR}/alignd")
