// Helpers shared by the C++ tests: a parameter file in .prm syntax and a check macro that
// makes a test fail with a message (ctest reads the exit code).
#pragma once

#include <aortic/fsi.h>
#include <aortic/tags.h>

#include <deal.II/base/function.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/quadrature.h>
#include <deal.II/fe/fe_values.h>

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

/**
 * Velocity and displacement of @p problem's state at t set to @p f (components v, u, p) at the
 * Q2 nodes, each value times @p weight(X) [1]; the discontinuous pressure and the state at
 * t_old are left alone.
 */
template <class Weight>
void
set_nodal_velocity_displacement(aortic::FSIProblem<2> &problem, const dealii::Function<2> &f,
                                const Weight &weight)
{
  const auto                  &fe = problem.get_fe();
  const dealii::Quadrature<2> nodes(fe.base_element(0).get_unit_support_points());
  dealii::FEValues<2> fv(problem.get_mapping(), fe, nodes, dealii::update_quadrature_points);
  std::vector<dealii::types::global_dof_index> dofs(fe.n_dofs_per_cell());
  dealii::Vector<double>                       value(5);
  aortic::StateVector                          state = problem.get_solution();
  for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
    {
      fv.reinit(cell);
      cell->get_dof_indices(dofs);
      for (unsigned int i = 0; i < dofs.size(); ++i)
        {
          const auto [c, k] = fe.system_to_component_index(i);
          if (c < 4)
            {
              const dealii::Point<2> &X = fv.quadrature_point(k);
              f.vector_value(X, value);
              state[dofs[i]] = weight(X) * value[c];
            }
        }
    }
  problem.set_state(state, problem.get_old_solution());
}

/**
 * The boundaries of a box made by deal.II's generators with colorize = true (0 left, 1
 * right, the others top and bottom) named as the channel's: inlet, outlet, channel wall;
 * each cell gets the material @p material_of(cell centre) [a tags::material id].
 */
template <class MaterialOf>
void
label_box(dealii::Triangulation<2> &tria, const MaterialOf &material_of)
{
  for (const auto &cell : tria.active_cell_iterators())
    {
      cell->set_material_id(material_of(cell->center()));
      for (const auto &face : cell->face_iterators())
        if (face->at_boundary())
          face->set_boundary_id(face->boundary_id() == 0 ? aortic::tags::boundary::inlet :
                                face->boundary_id() == 1 ? aortic::tags::boundary::outlet :
                                                           aortic::tags::boundary::channel_wall);
    }
}
