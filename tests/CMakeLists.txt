# One Catch2 executable per source folder; tests/<area>/ mirrors <area>/. Every TEST_CASE is its
# own CTest entry (catch_discover_tests at test time).
include(Catch)

add_library(alignd_test_main OBJECT main.cpp)
target_link_libraries(alignd_test_main PUBLIC Catch2::Catch2)

file(GLOB_RECURSE support_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp")
add_library(alignd_test_support STATIC ${support_sources})
alignd_target_defaults(alignd_test_support)
target_link_libraries(alignd_test_support PUBLIC Catch2::Catch2 Threads::Threads)
target_compile_definitions(alignd_test_support PUBLIC
  ALIGND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ALIGND_BINARY_DIR="${PROJECT_BINARY_DIR}")

set(area_libs_core alignd_core)
set(area_libs_epics alignd_epics)
set(area_libs_config alignd_config)
set(area_libs_twin alignd_twin)
set(area_libs_daemon alignd_daemon)
set(area_libs_bench alignd_bench)

foreach(area core epics config twin daemon bench)
  file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp")
  if(NOT test_sources)
    continue()
  endif()
  add_executable(test_${area} ${test_sources} $<TARGET_OBJECTS:alignd_test_main>)
  alignd_target_defaults(test_${area})
  target_link_libraries(test_${area} PRIVATE ${area_libs_${area}} alignd_test_support Catch2::Catch2)
  # Each test case starts the executable afresh; the environment keeps CA on loopback.
  catch_discover_tests(test_${area}
    DISCOVERY_MODE PRE_TEST
    TEST_PREFIX "${area}: "
    PROPERTIES ENVIRONMENT "EPICS_CA_AUTO_ADDR_LIST=NO;EPICS_CA_ADDR_LIST=127.0.0.1;ALIGND_TEST=1"
               TIMEOUT 300)
endforeach()

# Extra CTest entries (scripts, external clients) are declared by the areas themselves.
file(GLOB extra_cmake CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake")
foreach(f ${extra_cmake})
  include(${f})
endforeach()
