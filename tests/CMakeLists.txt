find_package(doctest REQUIRED)

add_library(regolith_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(regolith_doctest_main PUBLIC doctest::doctest regolith_dev)

# One executable per layer from tests/<layer>/test_*.cpp, so that adding a
# test file never edits this list.
foreach(layer core io gas grain coupling erosion ejecta scene layer)
  file(GLOB layer_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/test_*.cpp)
  if(layer_tests)
    add_executable(test_${layer} ${layer_tests})
    target_include_directories(test_${layer} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
    target_link_libraries(test_${layer} PRIVATE regolith::regolith regolith_dev regolith_doctest_main doctest::doctest)
    # One ctest entry per source file (doctest's --source-file filter), so `ctest -j2` keeps
    # both cores busy even in the build without OpenMP, and a failure names its file.
    foreach(test_file ${layer_tests})
      get_filename_component(stem ${test_file} NAME_WE)
      add_test(NAME ${layer}.${stem} COMMAND test_${layer} --source-file=*/${layer}/${stem}.cpp)
      set_tests_properties(${layer}.${stem} PROPERTIES LABELS "unit;${layer}" ENVIRONMENT "REGOLITH_QUIET=1")
    endforeach()
    # The longest files start first, so that `ctest -j2` does not end on one of them alone
    # (sanitizer build: test_transport 172 s, test_open_flows 100 s of a 274 s run).
    foreach(heavy gas.test_transport gas.test_open_flows grain.test_energy)
      if(TEST ${heavy})
        set_tests_properties(${heavy} PROPERTIES COST 1000)
      endif()
    endforeach()
  endif()
endforeach()

# Each public header compiles on its own (a build step, not a test binary).
# The header self-containment check runs in the release and serial builds (with and without
# OpenMP's paths); the sanitizer build would only repeat it at the same cost.
if(NOT REGOLITH_SANITIZE)
  add_subdirectory(headers)
endif()

# A downstream project: install regolith into a temporary prefix, then configure, build
# and run a consumer that finds it with find_package(regolith CONFIG REQUIRED).
if(NOT REGOLITH_SANITIZE)
  set(consumer_prefix ${CMAKE_BINARY_DIR}/consumer-prefix)
  add_test(NAME consumer_install
    COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${consumer_prefix})
  add_test(NAME consumer_build
    COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
      ${CMAKE_BINARY_DIR}/consumer-build --build-generator ${CMAKE_GENERATOR}
      --build-options -DCMAKE_PREFIX_PATH=${consumer_prefix} -DCMAKE_BUILD_TYPE=Release
      --test-command regolith_consumer)
  set_tests_properties(consumer_install PROPERTIES FIXTURES_SETUP regolith_installed LABELS consumer)
  set_tests_properties(consumer_build PROPERTIES FIXTURES_REQUIRED regolith_installed LABELS consumer)
endif()

# VTK files read back by VTK's own legacy reader (python3-vtk9, cmake/install-deps.sh): a
# writer makes one file of each kind io/vtk.hpp writes; the script checks counts, arrays and
# values. Skipped (exit 77) only where no python3 has the vtk module.
add_executable(vtk_samples io/vtk_samples.cpp)
target_link_libraries(vtk_samples PRIVATE regolith::regolith regolith_dev)
set(regolith_vtk_python "")
foreach(candidate /usr/bin/python3 /usr/local/bin/python3)
  if(NOT regolith_vtk_python AND EXISTS ${candidate})
    execute_process(COMMAND ${candidate} -c "import vtkmodules.vtkIOLegacy" RESULT_VARIABLE vtk_import_failed
                    OUTPUT_QUIET ERROR_QUIET)
    if(NOT vtk_import_failed)
      set(regolith_vtk_python ${candidate})
    endif()
  endif()
endforeach()
if(NOT regolith_vtk_python)
  find_program(regolith_vtk_python_any python3)
  set(regolith_vtk_python ${regolith_vtk_python_any})
endif()
set(regolith_vtk_python "${regolith_vtk_python}" PARENT_SCOPE)  # examples/ reads theirs back too
if(regolith_vtk_python)
  add_test(NAME vtk_readback COMMAND ${regolith_vtk_python} ${CMAKE_CURRENT_SOURCE_DIR}/io/vtk_readback.py
                                     $<TARGET_FILE:vtk_samples> ${CMAKE_CURRENT_BINARY_DIR}/vtk_readback_files)
  set_tests_properties(vtk_readback PROPERTIES LABELS "io" SKIP_RETURN_CODE 77)
endif()

# The grain phase appended to gas cell fields (coupling/grain_phase.hpp), read back by VTK's
# own reader with the same script: a Cartesian file and an axisymmetric one in the plume
# example's layout.
add_executable(grain_phase_vtk_samples coupling/grain_phase_vtk_samples.cpp)
target_link_libraries(grain_phase_vtk_samples PRIVATE regolith::regolith regolith_dev)
if(regolith_vtk_python)
  add_test(NAME vtk_readback_grain_phase
           COMMAND ${regolith_vtk_python} ${CMAKE_CURRENT_SOURCE_DIR}/io/vtk_readback.py
                   $<TARGET_FILE:grain_phase_vtk_samples> ${CMAKE_CURRENT_BINARY_DIR}/vtk_readback_grain_phase)
  set_tests_properties(vtk_readback_grain_phase PROPERTIES LABELS "io;coupling" SKIP_RETURN_CODE 77)
endif()

# Grain trajectories (scene/grain_statistics.hpp TrajectoryRecorder): polylines with per-line and
# per-point fields in the meridian plane and in 3D, read back by VTK's own reader.
add_executable(grain_statistics_vtk_samples scene/grain_statistics_vtk_samples.cpp)
target_link_libraries(grain_statistics_vtk_samples PRIVATE regolith::regolith regolith_dev)
if(regolith_vtk_python)
  add_test(NAME vtk_readback_grain_statistics
           COMMAND ${regolith_vtk_python} ${CMAKE_CURRENT_SOURCE_DIR}/io/vtk_readback.py
                   $<TARGET_FILE:grain_statistics_vtk_samples> ${CMAKE_CURRENT_BINARY_DIR}/vtk_readback_grain_statistics)
  set_tests_properties(vtk_readback_grain_statistics PROPERTIES LABELS "io;scene" SKIP_RETURN_CODE 77)
endif()
