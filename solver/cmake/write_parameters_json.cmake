# cmake -DSOLVER=aortic_solver -DOUTPUT=parameters.json -P write_parameters_json.cmake
# The solver's JSON listing into OUTPUT, written whole or not at all: a failed run leaves no
# half file behind for the workflow to read (and the build fails, naming the error).
execute_process(COMMAND ${SOLVER} --print-parameters json
  OUTPUT_FILE ${OUTPUT}.tmp
  ERROR_VARIABLE errors
  RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  file(REMOVE ${OUTPUT}.tmp)
  message(FATAL_ERROR "${SOLVER} --print-parameters json failed (${status}): ${errors}")
endif()
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
