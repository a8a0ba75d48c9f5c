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

add_library(aortic STATIC
  source/mesh.cc
  source/parameters.cc
  source/fsi.cc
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

# The Turek-Hron benchmark table (not part of ctest): `cmake --build build/solver --target bench`
# writes results/benchmarks/turek_hron.csv. BENCH_LEVELS / BENCH_CASES select what runs.
add_executable(aortic_turek_hron_bench app/turek_hron_bench.cc)
target_link_libraries(aortic_turek_hron_bench aortic)
deal_ii_setup_target(aortic_turek_hron_bench)

get_filename_component(AORTIC_REPO_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
set(BENCH_LEVELS "0,1,2" CACHE STRING "Mesh levels of the steady Turek-Hron cases")
set(BENCH_CASES "CSM1,CSM2,CFD1,CFD2,FSI1,CSM3,FSI2,FSI3" CACHE STRING "Turek-Hron cases to run")
set(BENCH_PYTHON ${AORTIC_REPO_ROOT}/.venv/bin/python CACHE FILEPATH "Python with meshing/")
if(DEFINED ENV{AORTIC_SHARED})
  set(BENCH_SHARED $ENV{AORTIC_SHARED})
else()
  get_filename_component(BENCH_SHARED ${AORTIC_REPO_ROOT}/../shared ABSOLUTE)
endif()
set(BENCH_DIR ${CMAKE_CURRENT_BINARY_DIR}/benchmarks)
string(REPLACE "," ";" BENCH_LEVEL_LIST "${BENCH_LEVELS}")
set(BENCH_MESH_COMMANDS)
foreach(level ${BENCH_LEVEL_LIST})
  list(APPEND BENCH_MESH_COMMANDS
    COMMAND ${BENCH_PYTHON} -m meshing turek-hron --refinement ${level}
            -o ${BENCH_DIR}/turek_hron_level${level}.msh)
endforeach()
add_custom_target(bench
  COMMAND ${CMAKE_COMMAND} -E make_directory ${BENCH_DIR}
  ${BENCH_MESH_COMMANDS}
  COMMAND aortic_turek_hron_bench --cases ${BENCH_CASES} --levels ${BENCH_LEVELS}
          --transient-level 0 --mesh-dir ${BENCH_DIR} --work-dir ${BENCH_DIR}
          --case-dir ${CMAKE_CURRENT_SOURCE_DIR}/cases/turek_hron
          --reference ${BENCH_SHARED}/reference/turek_hron_2006.json
          --output ${AORTIC_REPO_ROOT}/results/benchmarks/turek_hron.csv
  WORKING_DIRECTORY ${AORTIC_REPO_ROOT}
  DEPENDS aortic_turek_hron_bench
  USES_TERMINAL
  COMMENT "Turek-Hron benchmark table")

enable_testing()
add_subdirectory(tests)
