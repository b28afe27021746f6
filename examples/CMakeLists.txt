# Each examples/<name>/ holds one program, <name>.cpp (plus optional plot scripts).
# CLI11 (header-only) parses the command lines of the examples that include <CLI/CLI.hpp>.
find_package(CLI11 CONFIG REQUIRED)
file(GLOB example_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${example_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(name ${dir} NAME)
    if(EXISTS ${dir}/${name}.cpp)
      add_executable(${name} ${dir}/${name}.cpp)
      target_link_libraries(${name} PRIVATE regolith::regolith regolith_dev CLI11::CLI11)
    endif()
  endif()
endforeach()

# Every VTK file the examples write is read back by VTK's own legacy reader (python3-vtk9,
# tests/io/vtk_examples_readback.py): no error, every declared array present, every value
# finite. The plume runs a small configuration (a few seconds) with the default's empty
# cells and equilibrium-limited core.
if(REGOLITH_BUILD_TESTS AND regolith_vtk_python)
  set(vtk_example_runs
      "quickstart"
      "gas_relaxation"
      "grain_bed"
      "plume_impingement|--fine|0.1|--coarse|0.5|--cell|0.25|--radius|6|--steps|300|--sample|100|--emitted|400"
      "plume_surface|--quick")
  foreach(run IN LISTS vtk_example_runs)
    string(REPLACE "|" ";" run "${run}")
    list(GET run 0 name)
    list(LENGTH run length)
    set(arguments "")
    if(length GREATER 1)
      list(SUBLIST run 1 -1 arguments)
    endif()
    add_test(NAME vtk_example_${name}
             COMMAND ${regolith_vtk_python} ${PROJECT_SOURCE_DIR}/tests/io/vtk_examples_readback.py
                     ${CMAKE_CURRENT_BINARY_DIR}/vtk_readback_${name} $<TARGET_FILE:${name}> ${arguments})
    set_tests_properties(vtk_example_${name} PROPERTIES LABELS "io;examples" SKIP_RETURN_CODE 77
                                                        ENVIRONMENT "REGOLITH_QUIET=1")
  endforeach()
endif()

# The zero-dimensional gas-grain verification (reference section II D, issue 14) in its quick
# configuration (500 molecules, dt 1e-7 s, 0-20 ms, ~10 s): the example exits non-zero when a
# grain or gas velocity component or temperature leaves the ODE reference by more than 2 % of
# its total change at any output time.
if(REGOLITH_BUILD_TESTS)
  add_test(NAME example_gas_grain_relaxation
           COMMAND gas_grain_relaxation --quick --out ${CMAKE_CURRENT_BINARY_DIR}/gas_grain_relaxation_quick)
  set_tests_properties(example_gas_grain_relaxation PROPERTIES LABELS "coupling;examples"
                                                              ENVIRONMENT "REGOLITH_QUIET=1")
endif()

# The accuracy-vs-cost study (docs/accuracy-cost.md quotes its full run) in its quick form: every
# grain and gas dial runs (the gas on a 25 cm, r <= 6 m plume; ~40 s), and the program fails if
# the LSD restitution leaves its closed form or a plume's peak surface pressure leaves
# (0, 1.1 x the exit state's Pitot pressure) or a plume load is not finite.
if(REGOLITH_BUILD_TESTS AND TARGET accuracy_cost)
  add_test(NAME example_accuracy_cost
           COMMAND accuracy_cost --quick --out ${CMAKE_CURRENT_BINARY_DIR}/accuracy_cost_quick)
  set_tests_properties(example_accuracy_cost PROPERTIES LABELS "examples;grain;gas"
                                                       ENVIRONMENT "REGOLITH_QUIET=1")
endif()

# The wall layer alone at a stagnation point (docs/wall-layer.md; well under a second): the
# program fails on bad input or a layer that does not converge.
if(REGOLITH_BUILD_TESTS AND TARGET wall_layer)
  add_test(NAME example_wall_layer
           COMMAND wall_layer --edge stagnation --strain 5000 --pressure 4000 --edge-temperature 2000
                   --wall-temperature 200 --radius 0.1 --out ${CMAKE_CURRENT_BINARY_DIR}/wall_layer_quick)
  set_tests_properties(example_wall_layer PROPERTIES LABELS "layer;examples" ENVIRONMENT "REGOLITH_QUIET=1")
endif()
