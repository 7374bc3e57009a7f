# epics: Channel Access client over libca, devices, and the project's own CA server.
alignd_sources(epics_sources ${CMAKE_CURRENT_SOURCE_DIR})
list(FILTER epics_sources EXCLUDE REGEX "/fuzz/")
add_library(alignd_epics STATIC ${epics_sources})
alignd_target_defaults(alignd_epics)
target_link_libraries(alignd_epics PUBLIC alignd_core spdlog::spdlog Threads::Threads PRIVATE epics_ca)

# The CA server message fuzzer (clang, -DALIGND_FUZZ=ON): epics/fuzz/.
if(ALIGND_FUZZ)
  add_subdirectory(fuzz)
endif()
