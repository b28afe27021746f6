# Every public header compiles on its own: one generated translation unit per header under
# include/regolith/<layer>/, holding only `#include <that header>`, checked with -fsyntax-only
# (parse and semantic analysis, no code generation). Part of ALL, so a header that forgets an
# #include fails the build; a depfile per header re-checks only the headers whose include closure
# changed. Cost for the 52 layer headers: ~175 s of CPU (~1.5 min with -j2 on a 2-core machine).
# The umbrella headers (include/regolith/*.hpp) are left
# out: they only include layer headers, each checked here, and the tests and the consumer project
# compile every umbrella (they would add ~75 s, regolith.hpp alone ~18 s).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  message(STATUS "regolith: header self-containment check needs GCC or Clang; skipped")
  return()
endif()

file(GLOB_RECURSE public_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/regolith/*/*.hpp)

# The flags of project code (warnings as errors, -march) and the library's usage requirements.
# Dependencies' headers go in as -isystem, as CMake does for imported targets, so that their
# own warnings are not ours (the compiler's implicit directories are left out, as CMake does).
set(system_flags)
foreach(dep Eigen3::Eigen Boost::headers)
  get_target_property(dirs ${dep} INTERFACE_INCLUDE_DIRECTORIES)
  foreach(dir IN LISTS dirs)
    if(dir AND NOT dir IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
      list(APPEND system_flags -isystem ${dir})
    endif()
  endforeach()
endforeach()
set(check_flags
    -std=c++20 -fsyntax-only
    "$<TARGET_PROPERTY:regolith_dev,INTERFACE_COMPILE_OPTIONS>"
    -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_BINARY_DIR}/generated ${system_flags})
if(REGOLITH_HAVE_OPENMP)
  separate_arguments(omp_flags NATIVE_COMMAND "${OpenMP_CXX_FLAGS}")
  list(APPEND check_flags ${omp_flags})
endif()

set(stamps)
foreach(header IN LISTS public_headers)
  string(MAKE_C_IDENTIFIER ${header} id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/${id}.cpp)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/${id}.checked)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include <${header}>\n")
  add_custom_command(
    OUTPUT ${stamp}
    COMMAND ${CMAKE_CXX_COMPILER} ${check_flags} -MD -MF ${stamp}.d -MT ${stamp} ${tu}
    COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
    DEPENDS ${tu} ${PROJECT_SOURCE_DIR}/include/${header}
    DEPFILE ${stamp}.d
    COMMENT "Header alone: ${header}"
    COMMAND_EXPAND_LISTS VERBATIM)
  list(APPEND stamps ${stamp})
endforeach()
add_custom_target(test_headers ALL DEPENDS ${stamps})
