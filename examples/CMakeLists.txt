# Each examples/<name>/ holds one program, <name>.cpp (plus optional plot scripts). Their
# command lines are read by CLI11 through examples/common/cli.hpp: the examples link it, the
# library and its tests never do.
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

# The zero-dimensional gas-grain verification (reference section II D) in its quick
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

# The command lines (examples/common/cli.hpp): --help lists every option with its unit, default
# and range (no float noise: 0.0125, 1e8) and exits 0 without running; an unknown option, a
# value that is no number, a value outside its range and an unknown choice are refused by name
# with exit code 2 before anything runs. check_command_line.cmake checks code and output.
if(REGOLITH_BUILD_TESTS)
  function(regolith_cli_test name program exit_code match)  # further arguments: the command line
    string(JOIN "|" arguments ${ARGN})
    add_test(NAME cli_${name}
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}> "-DARGUMENTS=${arguments}"
                     -DEXIT_CODE=${exit_code} "-DMATCH=${match}" "-DREFUSE=000000[1-9]|99999[0-9]"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_command_line.cmake)
    set_tests_properties(cli_${name} PROPERTIES LABELS "examples;cli" ENVIRONMENT "REGOLITH_QUIET=1")
  endfunction()
  regolith_cli_test(quickstart_help quickstart 0 "Usage: quickstart \\[OPTIONS\\]" --help)
  regolith_cli_test(quickstart_unknown quickstart 2 "regolith: unknown option --bogus" --bogus)
  regolith_cli_test(grain_bed_extra grain_bed 2 "regolith: unexpected argument 3" 3)
  regolith_cli_test(gas_grain_relaxation_help gas_grain_relaxation 0
                    "--dt NUM +time step \\[s\\] \\(default 2e-9; 1e-7 with --quick; range > 0\\)" --help)
  regolith_cli_test(gas_grain_relaxation_not_a_number gas_grain_relaxation 2
                    "regolith: invalid --dt \\[s\\] = 'abc' \\(valid range: a number > 0\\)" --dt abc)
  regolith_cli_test(gas_grain_relaxation_range gas_grain_relaxation 2
                    "regolith: invalid --sub-steps = 0 \\(valid range: \\[1, 1048576\\]\\)" --sub-steps 0)
  regolith_cli_test(plume_impingement_help plume_impingement 0
                    "--fine NUM +graded: the finest cell \\[m\\] \\(default 0.0125; range > 0\\)" --help)
  regolith_cli_test(plume_impingement_range plume_impingement 2
                    "regolith: invalid --growth = 3 \\(valid range: \\[1, 2\\]\\)" --growth 3)
  regolith_cli_test(plume_impingement_choice plume_impingement 2
                    "regolith: invalid --grid = 'hex' \\(valid values: graded, uniform\\)" --grid hex)
  regolith_cli_test(ejecta_environment_help ejecta_environment 0 "primaries INT +primary meteoroids sampled" --help)
  regolith_cli_test(ejecta_environment_not_a_number ejecta_environment 2
                    "regolith: invalid primaries = '2e5x' \\(valid range: an integer >= 1\\)" 2e5x)
  regolith_cli_test(accuracy_cost_help accuracy_cost 0 "--only grain\\|gas\\|coupling\\|all" --help)
  regolith_cli_test(plume_surface_help plume_surface 0
                    "--diameter NUM +grain diameter \\[m\\] \\(default 0.001; range \\[1e-4, 0.005\\]\\)" --help)
  regolith_cli_test(plume_surface_not_a_number plume_surface 2
                    "regolith: invalid --diameter \\[m\\] = 'abc' \\(valid range: a number in \\[1e-4, 0.005\\]\\)"
                    --diameter abc)
  regolith_cli_test(plume_surface_graded_effects plume_surface 2 "--grid graded runs with --contacts on" --grid graded
                    --heat off)
  regolith_cli_test(accuracy_cost_choice accuracy_cost 2 "regolith: invalid --dial = 'cell' \\(valid values: cells, "
                    --dial cell)
endif()

# The smallest two-way scene: the program docs/scene-assembly.md shows, run in its quick form
# (the mass ledger must close), and the document checked to show the file as it is.
if(REGOLITH_BUILD_TESTS)
  add_test(NAME example_minimal_scene COMMAND minimal_scene WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(example_minimal_scene PROPERTIES LABELS "scene;examples" ENVIRONMENT "REGOLITH_QUIET=1")
  add_test(NAME docs_minimal_scene
           COMMAND ${CMAKE_COMMAND} -DDOC=${PROJECT_SOURCE_DIR}/docs/scene-assembly.md
                   -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/minimal_scene/minimal_scene.cpp
                   -P ${PROJECT_SOURCE_DIR}/cmake/check-doc-snippet.cmake)
  set_tests_properties(docs_minimal_scene PROPERTIES LABELS "docs")
endif()
