# ctest solver.version:
#   cmake -DSOLVER=aortic_solver -DPYPROJECT=pyproject.toml -P version.cmake
# aortic_solver --version prints "aortic_solver <version>" with pyproject.toml's version,
# read here from the file as it is now (so a version changed there without a rebuild of
# the solver is caught), and a run says the same in its first line.
file(READ ${PYPROJECT} text)
string(REPLACE "\r" "" text "${text}")
# The [project] table's version line (TOML: a key = "string" line; tool tables after it
# may have versions of their own).
if(NOT text MATCHES "(^|\n)\\[project\\]\n(([^[\n][^\n]*)?\n)*[ \t]*version[ \t]*=[ \t]*\"([^\"]+)\"")
  message(FATAL_ERROR "${PYPROJECT}: no version in its [project] table")
endif()
set(expected "aortic_solver ${CMAKE_MATCH_4}")

execute_process(COMMAND ${SOLVER} --version
  OUTPUT_VARIABLE out ERROR_VARIABLE errors RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "--version exited with ${status}: ${errors}")
endif()
if(NOT out STREQUAL "${expected}\n")
  string(STRIP "${out}" out)
  message(FATAL_ERROR "--version printed '${out}', expected '${expected}'")
endif()
message(STATUS "ok: --version prints '${expected}'")

# A run (here one that stops at once: its file does not exist) starts with the same line.
execute_process(COMMAND ${SOLVER} no_such_case.prm
  OUTPUT_VARIABLE out ERROR_VARIABLE errors RESULT_VARIABLE status)
if(NOT status EQUAL 1 OR NOT out MATCHES "^${expected}\n")
  message(FATAL_ERROR "a run's output begins '${out}' (exit ${status}), expected '${expected}'")
endif()
message(STATUS "ok: a run's first line is '${expected}'")

# --version takes nothing after it.
execute_process(COMMAND ${SOLVER} --version extra
  OUTPUT_VARIABLE out ERROR_VARIABLE errors RESULT_VARIABLE status)
if(NOT status EQUAL 1 OR NOT errors MATCHES "--version")
  message(FATAL_ERROR "--version extra: exit ${status}, '${errors}' (expected the usage, exit 1)")
endif()
message(STATUS "ok: --version extra is refused with the usage")
