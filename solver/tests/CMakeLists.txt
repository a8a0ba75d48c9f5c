# C++ tests, run by ctest (make test runs them together with pytest).
