# ctest solver.parameters_json:
#   cmake -DSOLVER=aortic_solver -DLISTING=parameters.json -P parameters_json.cmake
# aortic_solver --print-parameters json is JSON (CMake's string(JSON) parser fails on
# anything else), holds deal.II's fields per entry with the defaults of the solver's
# table, and the build's parameters.json is the same text (written with this binary).
execute_process(COMMAND ${SOLVER} --print-parameters json
  OUTPUT_VARIABLE json ERROR_VARIABLE errors RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "--print-parameters json exited with ${status}: ${errors}")
endif()

function(expect section entry field expected)
  string(JSON value ERROR_VARIABLE error GET "${json}" "${section}" "${entry}" ${field})
  if(error)
    message(FATAL_ERROR "${section}/${entry} ${field}: ${error}")
  endif()
  if(NOT value STREQUAL expected)
    message(FATAL_ERROR "${section}/${entry} ${field} is '${value}', expected '${expected}'")
  endif()
  message(STATUS "ok: ${section}/${entry} ${field} = '${value}'")
endfunction()

# Defaults as the table writes them (1e-5 s, not 0.00001), in entries of both source files.
expect("Time" "Minimum time step" default_value "1e-5")
expect("Time" "Minimum time step" value "1e-5")
expect("Fluid" "Kinematic viscosity" default_value "1e-3")
expect("Solid" "Young's modulus" default_value "1.4e6")
expect("Linear solver" "Solver" default_value "MUMPS")
expect("Rupture" "Maximum conversions per step" default_value "4")
# The limits a reader can check against, and the documentation with its unit.
expect("Mesh" "Global refinements" pattern_description "[Integer range 0...10 (inclusive)]")
expect("Linear solver" "Solver" pattern_description "[Selection MUMPS|UMFPACK|KLU|FGMRES ]")
string(JSON doc GET "${json}" "Time" "Minimum time step" documentation)
if(NOT doc MATCHES "^Floor of the cut time step \\[s\\]")
  message(FATAL_ERROR "Time/Minimum time step's documentation is '${doc}'")
endif()

# Every subsection of the solver is there.
foreach(section "Boundary conditions" "Finite elements" "Fluid" "Inactive cells"
        "Linear solver" "Mesh" "Mesh motion" "Newton" "Output" "Rupture" "Solid" "Time")
  string(JSON type ERROR_VARIABLE error TYPE "${json}" "${section}")
  if(error OR NOT type STREQUAL "OBJECT")
    message(FATAL_ERROR "no subsection ${section} in the listing")
  endif()
endforeach()

if(NOT EXISTS ${LISTING})
  message(FATAL_ERROR "${LISTING} is missing: the build writes it after aortic_solver")
endif()
file(READ ${LISTING} built)
if(NOT built STREQUAL json)
  message(FATAL_ERROR "${LISTING} differs from what aortic_solver prints now (not rebuilt?)")
endif()
message(STATUS "ok: ${LISTING} is the listing of this aortic_solver")
