# C++ tests, run by ctest (make test runs them together with pytest).
# Each test is a program that exits non-zero with a message when a check fails.
set(AORTIC_CXX_TESTS
  jacobian_fd
  mms_steady)
foreach(t ${AORTIC_CXX_TESTS})
  add_executable(test_${t} ${t}.cc)
  target_link_libraries(test_${t} aortic)
  deal_ii_setup_target(test_${t})
  add_test(NAME solver.${t} COMMAND test_${t})
  set_tests_properties(solver.${t} PROPERTIES TIMEOUT 300)
endforeach()
