# The compiled part of the project: a library of the FSI solver's pieces and thin programs
# on top of it (deal.II tutorial style). Configure with
#   cmake -S solver -B build/solver -DCMAKE_BUILD_TYPE=Release
cmake_minimum_required(VERSION 3.19)

find_package(deal.II 9.4 REQUIRED
  HINTS ${deal.II_DIR} ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
deal_ii_initialize_cached_variables()

project(aortic_fsci CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Debug or Release" FORCE)
endif()

# The tag table shared with meshing/: one JSON file, compiled into named constants.
set(AORTIC_TAG_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/../meshing/tags.json)
include(cmake/generate_tags.cmake)
aortic_generate_tag_header(${AORTIC_TAG_TABLE}
  ${CMAKE_CURRENT_BINARY_DIR}/generated/aortic/tags.h)

# The version: pyproject.toml's, into a header (aortic_solver --version).
set(AORTIC_PYPROJECT ${CMAKE_CURRENT_SOURCE_DIR}/../pyproject.toml)
include(cmake/project_version.cmake)
aortic_read_project_version(${AORTIC_PYPROJECT} AORTIC_VERSION)
aortic_generate_version_header(${AORTIC_VERSION}
  ${CMAKE_CURRENT_BINARY_DIR}/generated/aortic/version.h)
message(STATUS "aortic-fsci version ${AORTIC_VERSION} (pyproject.toml)")

# The library, one job per file: parameters, meshes, the FSI problem's setup, the physics
# of a cell, assembly, linear solves, Newton, outputs, checkpoints and their file, the run, the
# Windkessel outlets, the energy terms, adaptive steps, and rupture.
add_library(aortic STATIC
  source/parameters.cc
  source/mesh.cc
  source/fsi_setup.cc
  source/fsi_cell.cc
  source/fsi_assembly.cc
  source/fsi_linear_solver.cc
  source/fsi_iterative.cc
  source/fsi_newton.cc
  source/fsi_outputs.cc
  source/fsi_checkpoint.cc
  source/checkpoint_file.cc
  source/fsi_run.cc
  source/windkessel_outlets.cc
  source/fsi_energy.cc
  source/fsi_adaptive.cc
  source/step_error_control.cc
  source/rupture.cc)
target_include_directories(aortic PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
deal_ii_setup_target(aortic)

add_executable(mesh_info app/mesh_info.cc)
target_link_libraries(mesh_info aortic)
deal_ii_setup_target(mesh_info)

# The FSI solver program.
add_executable(aortic_solver app/aortic_solver.cc)
target_link_libraries(aortic_solver aortic)
deal_ii_setup_target(aortic_solver)

# Every entry's default, documentation and pattern as JSON, written whenever aortic_solver
# is rebuilt (its file is a dependency), so that the workflow and the manual can read the
# solver's defaults and limits without running it.
set(AORTIC_PARAMETERS_JSON ${CMAKE_CURRENT_BINARY_DIR}/parameters.json)
add_custom_command(OUTPUT ${AORTIC_PARAMETERS_JSON}
  COMMAND ${CMAKE_COMMAND} -DSOLVER=$<TARGET_FILE:aortic_solver> -DOUTPUT=${AORTIC_PARAMETERS_JSON}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/write_parameters_json.cmake
  DEPENDS aortic_solver ${CMAKE_CURRENT_SOURCE_DIR}/cmake/write_parameters_json.cmake
  COMMENT "Writing parameters.json (aortic_solver --print-parameters json)"
  VERBATIM)
add_custom_target(parameters_json ALL DEPENDS ${AORTIC_PARAMETERS_JSON})

# The Turek-Hron benchmark program (not part of ctest). The workflow runs it, one job per case
# and mesh level: `make bench` (= snakemake benchmarks) writes results/benchmarks/.
add_executable(aortic_turek_hron_bench app/turek_hron_bench.cc)
target_link_libraries(aortic_turek_hron_bench aortic)
deal_ii_setup_target(aortic_turek_hron_bench)

enable_testing()
add_subdirectory(tests)
