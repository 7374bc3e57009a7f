# alignd-bench: the one entry to every benchmark. Each file in suites/ defines
#   void bench_<name>(const alignd::bench::Args&)
# and the registry below is generated from the file names, so a suite is added by adding a file.
file(GLOB suite_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/suites/*.cpp")
set(decls "")
set(entries "")
foreach(f ${suite_files})
  get_filename_component(name ${f} NAME_WE)
  string(APPEND decls "void bench_${name}(const Args&);\n")
  string(APPEND entries "    {\"${name}\", &bench_${name}},\n")
endforeach()
configure_file(registry.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/registry.cpp @ONLY)

# Benchmark problems (bench/problems/, one file each) shared by the suites.
file(GLOB problem_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/problems/*.cpp")
add_library(alignd_bench STATIC ${suite_files} ${problem_files} ${CMAKE_CURRENT_BINARY_DIR}/registry.cpp bench.cpp)
alignd_target_defaults(alignd_bench)
target_link_libraries(alignd_bench PUBLIC alignd_core alignd_epics alignd_config alignd_twin alignd_daemon)

add_executable(alignd-bench main.cpp)
alignd_target_defaults(alignd-bench)
target_link_libraries(alignd-bench PRIVATE alignd_bench)
install(TARGETS alignd-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
