# Project-wide settings for the project's own targets: warnings as errors, the repository root on
# the include path (headers are included as "core/gp/gp.h").
function(alignd_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  # GCC 12 reports a false -Wrestrict inside libstdc++'s std::string operator+ at -O2/-O3
  # (GCC bug 105329); it is no finding of ours.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  # Instrumented code makes GCC 12 report warnings that are not findings (-Wmaybe-uninitialized
  # inside libstdc++'s <regex> and std::function under -fsanitize, as GCC's manual warns). The
  # warnings are still printed; the release build is the -Werror gate.
  if(ALIGND_SANITIZE)
    target_compile_options(${target} PRIVATE -Wno-error)
  endif()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
endfunction()

# Collects the .cpp files under a folder, leaving out the executable's main.cpp.
function(alignd_sources out dir)
  file(GLOB_RECURSE found CONFIGURE_DEPENDS "${dir}/*.cpp")
  list(FILTER found EXCLUDE REGEX "/main\\.cpp$")
  set(${out} ${found} PARENT_SCOPE)
endfunction()
