// Helpers shared by the C++ tests: a parameter file in .prm syntax and a check macro that
// makes a test fail with a message (ctest reads the exit code).
#pragma once

#include <aortic/fsi.h>

#include <deal.II/base/parameter_handler.h>

#include <cstdlib>
#include <iostream>
#include <string>

#define CHECK(cond, msg)                                                        \
  do                                                                            \
    {                                                                           \
      if (!(cond))                                                              \
        {                                                                       \
          std::cerr << "FAILED: " << msg << "  [" #cond "]" << std::endl;       \
          std::exit(1);                                                         \
        }                                                                       \
      else                                                                      \
        std::cout << "ok: " << msg << std::endl;                                \
    }                                                                           \
  while (false)

inline aortic::parameters::All
parameters_from(const std::string &text, const unsigned int dim = 2)
{
  dealii::ParameterHandler prm;
  return aortic::read_parameters_from_string(text, dim, prm);
}
