# core: pure C++ on Eigen and NLopt. No EPICS, no YAML.
alignd_sources(core_sources ${CMAKE_CURRENT_SOURCE_DIR})
add_library(alignd_core STATIC ${core_sources})
alignd_target_defaults(alignd_core)
target_link_libraries(alignd_core PUBLIC Eigen3::Eigen NLopt::nlopt Threads::Threads)
