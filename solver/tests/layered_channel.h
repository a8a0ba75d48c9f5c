// The paper's layered channel (Schussnig et al. 2019) as a coarse deal.II mesh for the rupture tests:
// 0.05 m long in 25 cells of 2 mm; bottom to top the lower wall [0, 0.003] m (1 cell), the
// lumen [0.003, 0.0285] m (6 cells), the flap (0.1 mm, 1 cell), the rupturable layer
// (0.1 mm, 1 cell) and the outer wall up to 0.0315 m (1 cell). With an entry tear, the flap
// cell with centre x = 0.025 m (x in [0.024, 0.026] m, the tear of
// config/cases/dissection_entry_tear.yaml) is material entry_tear. Boundary ids as the
// meshing/ channel: inlet/outlet of the lumen, the two ends of each wall layer, outer
// bottom/top. Parameters: the paper's physics, inflow and time step.
#pragma once

#include "common.h"

#include <aortic/tags.h>

#include <deal.II/grid/grid_generator.h>

#include <string>
#include <vector>

namespace layered_channel
{
  using namespace dealii;
  namespace material = aortic::tags::material;
  namespace boundary = aortic::tags::boundary;

  // Layer tops [m] and their materials, bottom to top.
  inline types::material_id
  material_at(const double y)
  {
    if (y < 0.003)
      return material::lower_wall;
    if (y < 0.0285)
      return material::fluid;
    if (y < 0.0286)
      return material::flap;
    if (y < 0.0287)
      return material::rupturable_layer;
    return material::outer_wall;
  }

  inline void
  make_mesh(Triangulation<2> &tria, const bool entry_tear)
  {
    const std::vector<double> dx(25, 0.002);
    std::vector<double>       dy = {0.003};
    for (unsigned int i = 0; i < 6; ++i)
      dy.push_back(0.0255 / 6);
    dy.insert(dy.end(), {1e-4, 1e-4, 0.0028});
    GridGenerator::subdivided_hyper_rectangle(tria, {dx, dy}, Point<2>(0, 0),
                                              Point<2>(0.05, 0.0315));
    for (const auto &cell : tria.active_cell_iterators())
      {
        const Point<2> c = cell->center();
        types::material_id m = material_at(c[1]);
        if (entry_tear && m == material::flap && c[0] > 0.024 && c[0] < 0.026)
          m = material::entry_tear;
        cell->set_material_id(m);
      }
    for (const auto &cell : tria.active_cell_iterators())
      for (const unsigned int f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          {
            const auto m  = cell->material_id();
            const bool in = f == 0, out = f == 1;
            types::boundary_id b = f == 2 ? boundary::outer_bottom : boundary::outer_top;
            if (in || out)
              b = m == material::fluid      ? (in ? boundary::inlet : boundary::outlet) :
                  m == material::lower_wall ? (in ? boundary::lower_wall_inlet_end :
                                                    boundary::lower_wall_outlet_end) :
                  m == material::flap       ? (in ? boundary::flap_inlet_end :
                                                    boundary::flap_outlet_end) :
                  m == material::rupturable_layer ? (in ? boundary::layer_inlet_end :
                                                          boundary::layer_outlet_end) :
                                                    (in ? boundary::outer_wall_inlet_end :
                                                          boundary::outer_wall_outlet_end);
            cell->face(f)->set_boundary_id(b);
          }
  }

  /** The paper's case (Schussnig et al. 2019) for this mesh; @p extra is appended (PRM syntax); the
   * paper's inflow profile is multiplied by @p inflow_scale [1]. */
  inline std::string
  parameters(const std::string &solid_materials, const std::string &fluid_materials,
             const std::string &zones, const double end_time, const std::string &extra = "",
             const double inflow_scale = 1.)
  {
    const std::string ends = "lower_wall_inlet_end: 0, 0; lower_wall_outlet_end: 0, 0; "
                             "flap_inlet_end: 0, 0; flap_outlet_end: 0, 0; "
                             "layer_inlet_end: 0, 0; layer_outlet_end: 0, 0; "
                             "outer_wall_inlet_end: 0, 0; outer_wall_outlet_end: 0, 0";
    return R"(
subsection Fluid
  set Density = 1000
  set Kinematic viscosity = 3.5e-6
  set Material ids = )" + fluid_materials + R"(
end
subsection Solid
  set Density = 1200
  set Young's modulus = 4e5
  set Poisson's ratio = 0.48
  set Material ids = )" + solid_materials + R"(
end
subsection Mesh motion
  set Alpha_u = 1e-8
end
subsection Boundary conditions
  set Constants = S=)" + std::to_string(inflow_scale) + R"(
  set Velocity = inlet: S*(-11072.66*y^2 + 348.79*y - 0.95), 0; )" + ends + R"(
  set Displacement = inlet: 0, 0; outlet: 0, 0; )" + ends + R"(
  set Do-nothing outflow = outlet
end
subsection Time
  set Steady = false
  set End time = )" + std::to_string(end_time) + R"(
  set Time step = 1e-3
end
subsection Output
  set Directory = rupture_test_output
  set Write snapshots = false
  set Verbose = false
end
subsection Rupture
  set Failure zones = )" + zones + R"(
end
)" + extra;
  }
} // namespace layered_channel
