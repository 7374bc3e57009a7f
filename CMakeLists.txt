cmake_minimum_required(VERSION 3.25)
project(alignd VERSION 0.1.0 LANGUAGES CXX C
        DESCRIPTION "Autonomous Bayesian alignment of x-ray and electron beamlines over EPICS Channel Access")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ALIGND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ALIGND_TESTS "Build the Catch2 test suite" ON)
option(ALIGND_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(GNUInstallDirs)
include(cmake/AligndTarget.cmake)

if(ALIGND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt 2.7 REQUIRED)
find_package(spdlog 1.10 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)

# Debian's libca-dev and libcom-dev ship the shared libraries without headers or CMake files;
# epics/ca_api.h declares the C API we call.
find_library(EPICS_CA_LIBRARY NAMES ca REQUIRED)
find_library(EPICS_COM_LIBRARY NAMES Com REQUIRED)
add_library(epics_ca INTERFACE)
target_link_libraries(epics_ca INTERFACE ${EPICS_CA_LIBRARY} ${EPICS_COM_LIBRARY})

add_subdirectory(core)
add_subdirectory(epics)
add_subdirectory(config)
add_subdirectory(twin)
add_subdirectory(daemon)
add_subdirectory(bench)

if(ALIGND_TESTS)
  enable_testing()
  find_package(Catch2 2.13 REQUIRED)
  add_subdirectory(tests)
endif()

install(DIRECTORY systemd/ DESTINATION lib/systemd/system FILES_MATCHING PATTERN "*.service")
install(DIRECTORY config/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/alignd FILES_MATCHING PATTERN "*.yaml")
install(DIRECTORY panels/ DESTINATION ${CMAKE_INSTALL_DATADIR}/alignd/panels FILES_MATCHING PATTERN "*.bob")
include(cmake/Packaging.cmake)
