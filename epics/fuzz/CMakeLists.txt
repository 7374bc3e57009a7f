# libFuzzer target for the CA server's message parser and handlers (clang only):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DALIGND_FUZZ=ON -DALIGND_TESTS=OFF
#   cmake --build build-fuzz --target ca_message_fuzz
#   build-fuzz/epics/fuzz/ca_message_fuzz -max_total_time=60 <work-dir> epics/fuzz/corpus
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ALIGND_FUZZ needs clang (CC=clang CXX=clang++)")
endif()
file(GLOB server_sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/epics/server/*.cpp")
add_executable(ca_message_fuzz ca_message_fuzz.cpp ${server_sources})
alignd_target_defaults(ca_message_fuzz)
target_compile_options(ca_message_fuzz PRIVATE -g -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(ca_message_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(ca_message_fuzz PRIVATE spdlog::spdlog Threads::Threads)
