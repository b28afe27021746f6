find_package(benchmark REQUIRED)
# Every benchmarks/bench_*.cpp becomes one program. Problems too large for a smoke run
# carry "Large" in their benchmark name; CI runs the rest once with a tiny min time.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE regolith::regolith regolith_dev benchmark::benchmark benchmark::benchmark_main)
  # The smoke-scale scenes the tests also run (tests/support/smoke_plume_surface.hpp).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  if(REGOLITH_BUILD_TESTS)
    add_test(NAME smoke_${name} COMMAND ${name} --benchmark_min_time=0 --benchmark_filter=-Large)
    set_tests_properties(smoke_${name} PROPERTIES LABELS "benchmark" ENVIRONMENT "REGOLITH_QUIET=1")
  endif()
endforeach()
