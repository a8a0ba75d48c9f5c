# C++ tests, run by ctest (make test runs them together with pytest).
# Each test is a program that exits non-zero with a message when a check fails.
set(AORTIC_CXX_TESTS
  adaptive_steps
  benchmark_verdict
  boundary_terms
  jacobian_fd
  mesh_inversion
  mesh_motion_stiffening
  mms_steady
  mms_transient
  newton
  parameters
  periodic
  rupture_conversion
  rupture_criteria
  rupture_physics
  turek_hron
  windkessel)
foreach(t ${AORTIC_CXX_TESTS})
  add_executable(test_${t} ${t}.cc)
  target_link_libraries(test_${t} aortic)
  deal_ii_setup_target(test_${t})
endforeach()

foreach(t adaptive_steps boundary_terms jacobian_fd mesh_inversion mesh_motion_stiffening mms_steady mms_transient newton parameters periodic rupture_conversion windkessel)
  add_test(NAME solver.${t} COMMAND test_${t})
  set_tests_properties(solver.${t} PROPERTIES TIMEOUT 300)
endforeach()

# The program's listing of its entries as JSON (and the build's parameters.json), and its
# version against pyproject.toml's: scripts run by CMake, which parses JSON itself.
add_test(NAME solver.parameters_json
  COMMAND ${CMAKE_COMMAND} -DSOLVER=$<TARGET_FILE:aortic_solver>
          -DLISTING=${AORTIC_PARAMETERS_JSON} -P ${CMAKE_CURRENT_SOURCE_DIR}/parameters_json.cmake)
add_test(NAME solver.version
  COMMAND ${CMAKE_COMMAND} -DSOLVER=$<TARGET_FILE:aortic_solver> -DPYPROJECT=${AORTIC_PYPROJECT}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake)
set_tests_properties(solver.parameters_json solver.version PROPERTIES TIMEOUT 60)

# The Jacobian on 2 MPI processes along random directions (the Windkessel rows on the
# processes that own them); mpirun's own timeout ends processes that part ways.
find_program(AORTIC_MPIRUN mpirun)
if(AORTIC_MPIRUN)
  add_test(NAME solver.jacobian_fd.two_processes
    COMMAND ${AORTIC_MPIRUN} -np 2 --oversubscribe --timeout 300 $<TARGET_FILE:test_jacobian_fd> directions)
  set_tests_properties(solver.jacobian_fd.two_processes PROPERTIES TIMEOUT 320
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
endif()

# Rupture physics on the paper's layered channel (a coarse deal.II mesh, layered_channel.h).
foreach(mode whole closed tear cuts)
  add_test(NAME solver.rupture_physics.${mode} COMMAND test_rupture_physics ${mode})
  set_tests_properties(solver.rupture_physics.${mode} PROPERTIES TIMEOUT 300)
endforeach()

# Failure computed from the solution on the same channel, against the analytic wall stress.
foreach(mode step below limit damage refusals nonlocal)
  add_test(NAME solver.rupture_criteria.${mode} COMMAND test_rupture_criteria ${mode})
  set_tests_properties(solver.rupture_criteria.${mode} PROPERTIES TIMEOUT 300)
endforeach()

# Turek-Hron benchmarks on the level-0 mesh of meshing/ (written once by a fixture) against
# the published values, kept with their citation beside the case files.
get_filename_component(AORTIC_REPO ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(AORTIC_PYTHON ${AORTIC_REPO}/.venv/bin/python CACHE FILEPATH
  "Python with the meshing package (the project's venv)")
set(TH_CASES ${CMAKE_CURRENT_SOURCE_DIR}/../cases/turek_hron)
set(TH_MESH ${CMAKE_CURRENT_BINARY_DIR}/turek_hron_level0.msh)
add_test(NAME solver.turek_hron.mesh
  COMMAND ${AORTIC_PYTHON} -m meshing turek-hron --refinement 0 -o ${TH_MESH}
  WORKING_DIRECTORY ${AORTIC_REPO})
set_tests_properties(solver.turek_hron.mesh PROPERTIES FIXTURES_SETUP turek_hron_mesh TIMEOUT 120)
# The steady cases against the published values; the transient case files, which only
# `make bench` runs in full, by their first step (1 ms) against what that step must give
# (turek_hron.cc says what), so that a bad entry or a broken term is caught here.
add_test(NAME solver.benchmark_verdict COMMAND test_benchmark_verdict ${TH_CASES})
foreach(case CFD1 CFD2 CSM1 CSM2 FSI1)
  add_test(NAME solver.turek_hron.${case}
    COMMAND test_turek_hron ${case} ${TH_CASES}/${case}.prm ${TH_MESH}
            ${TH_CASES}/turek_hron_2006.json ${TH_CASES}/targets.json)
  set_tests_properties(solver.turek_hron.${case} PROPERTIES FIXTURES_REQUIRED turek_hron_mesh
    TIMEOUT 300)
endforeach()
foreach(case CFD3 CSM3 FSI2 FSI3)
  add_test(NAME solver.turek_hron.${case}.first_step
    COMMAND test_turek_hron ${case} ${TH_CASES}/${case}.prm ${TH_MESH}
            ${TH_CASES}/turek_hron_2006.json ${TH_CASES}/targets.json --first-step)
  set_tests_properties(solver.turek_hron.${case}.first_step PROPERTIES
    FIXTURES_REQUIRED turek_hron_mesh TIMEOUT 300)
endforeach()
