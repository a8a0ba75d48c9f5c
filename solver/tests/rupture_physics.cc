// Rupture by cell conversion, physics checks on the paper's layered channel (coarse deal.II mesh of
// layered_channel.h, the paper's physics, inflow and time step):
//
//   test_rupture_physics whole    whole solid converted at t = 0 == a pure fluid run
//   test_rupture_physics closed   a closed false lumen keeps its current area (incompressible)
//   test_rupture_physics tear     with an entry tear, fluid enters the false lumen
//   test_rupture_physics cuts     time-step cuts on Newton failure, and their floor
//
// Tolerances are explained at each check.
#include "common.h"
#include "layered_channel.h"

#include <aortic/kinematics.h>
#include <aortic/statistics_table.h>
#include <aortic/rupture.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/vector_tools.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace dealii;
namespace material = aortic::tags::material;

namespace
{
  const std::string walls = "lower_wall, flap, rupturable_layer, outer_wall";

  // Column @p name of a statistics.txt (header "name[unit] ...").
  std::vector<double>
  column(const std::string &file, const std::string &name)
  {
    return aortic::table_column(aortic::read_statistics_table(file), name);
  }

  std::unique_ptr<aortic::FSIProblem<2>>
  make_problem(const std::string &text, const bool entry_tear, const std::string &dir)
  {
    auto prm              = parameters_from(text);
    prm.output.directory  = dir;
    auto problem          = std::make_unique<aortic::FSIProblem<2>>(prm);
    layered_channel::make_mesh(problem->get_triangulation(), entry_tear);
    problem->setup();
    return problem;
  }

  /** Both time levels at rest with the Dirichlet data of t = 0 and the cells that fail at
   *  t = 0 converted, their pressure unknowns started (as a run from rest begins). */
  void
  start_at_rest(aortic::FSIProblem<2> &p)
  {
    aortic::StateVector rest = p.make_state_vector();
    p.apply_dirichlet(rest, 0.);
    p.set_state(rest, rest);
    p.convert_failed_cells(0.);
    p.set_state(p.get_solution(), p.get_solution());
  }

  // --------------------------------------------------------------------------------------
  // (b) Every solid cell converted at t = 0 turns the problem into the pure-fluid problem on
  // the same mesh: the same equations in every cell, the same start (zero pressure: the
  // start value of converted cells is the mean of zero neighbours). The two runs must agree
  // to the Newton tolerance: each stops at a relative residual of 1e-12 (set below); the
  // Jacobian has a condition number far below 1e4 relative to that, so 1e-8 relative in the
  // state is a safe bound for "equal to solver tolerance". A run in which only the outer
  // wall converts differs by order one: the comparison can fail.
  int
  whole()
  {
    const std::string tight = "subsection Newton\n  set Relative tolerance = 1e-12\n"
                              "  set Reuse Jacobian = false\nend\n";
    const double end = 0.003; // s: three steps of the impulsive start
    auto converted = make_problem(layered_channel::parameters(walls, "fluid", walls + ": -1", end,
                                                              tight),
                                  false, "rupture_whole_converted");
    auto fluid     = make_problem(layered_channel::parameters("", "fluid, " + walls, "", end, tight),
                              false, "rupture_whole_fluid");
    auto partial   = make_problem(layered_channel::parameters(walls, "fluid", "outer_wall: -1", end,
                                                            tight),
                                false, "rupture_whole_partial");
    converted->run();
    fluid->run();
    partial->run();
    CHECK(converted->get_cell_states().n_converted() == 25 * 4, "all 100 wall cells converted");
    aortic::StateVector diff = converted->get_solution();
    diff -= fluid->get_solution();
    const double rel = diff.l2_norm() / fluid->get_solution().l2_norm();
    std::cout << "  |x_converted - x_fluid| / |x_fluid| = " << rel << std::endl;
    CHECK(rel < 1e-8, "the converted run equals the pure-fluid run to solver tolerance");
    diff = partial->get_solution();
    diff -= fluid->get_solution();
    const double rel_partial = diff.l2_norm() / fluid->get_solution().l2_norm();
    std::cout << "  |x_partial - x_fluid| / |x_fluid| = " << rel_partial << std::endl;
    CHECK(rel_partial > 1e-3, "a run with only the outer wall converted differs (sensitivity)");
    // The tables agree too, and the converted run reports its false lumen: all wall cells,
    // reference area = the walls' area 0.05 m x (0.003 + 0.0001 + 0.0001 + 0.0028) m.
    const auto vc = column("rupture_whole_converted/statistics.txt", "v_max");
    const auto vf = column("rupture_whole_fluid/statistics.txt", "v_max");
    CHECK(vc.size() == 3 && vf.size() == 3 && std::abs(vc[2] - vf[2]) <= 1e-8 * vf[2],
          "v_max agrees in the tables");
    const auto area = column("rupture_whole_converted/statistics.txt", "false_lumen_area_ref");
    CHECK(std::abs(area[2] - 0.05 * 0.006) < 1e-12, "false_lumen_area_ref = 3e-4 m^2");
    return 0;
  }

  // --------------------------------------------------------------------------------------
  // Fluxes through the boundary of the converted region L in the current configuration, by
  // face integrals (independent of the cell integrals of the residual), with outward
  // reference normal N and cof(F) = J F^-T (Nanson: n ds = cof(F) N dS):
  //   net   = int_dL cof(F) N . v dS           [m^2/s]
  //   gross = int_dL |cof(F) N . v| dS         [m^2/s]
  //   swept = int_dL |cof(F) N . (u - u_old)| dS [m^2], the area the boundary sweeps in a step
  struct Fluxes
  {
    double net = 0, gross = 0, swept = 0;
  };

  Fluxes
  boundary_fluxes(const aortic::FSIProblem<2> &p)
  {
    Fluxes          out;
    const QGauss<1> face_quad(4); // the integrands are polynomials of degree <= 3 along a face
    FEFaceValues<2> fv(p.get_mapping(), p.get_fe(), face_quad,
                       update_values | update_gradients | update_JxW_values |
                         update_normal_vectors);
    std::vector<Vector<double>>            v(face_quad.size(), Vector<double>(5)), v_old = v;
    std::vector<std::vector<Tensor<1, 2>>> g(face_quad.size(), std::vector<Tensor<1, 2>>(5));
    for (const auto &cell : p.get_dof_handler().active_cell_iterators())
      {
        if (p.get_cell_states().state(cell->active_cell_index()) != aortic::CellState::converted)
          continue;
        for (const unsigned int f : cell->face_indices())
          {
            if (!cell->at_boundary(f) &&
                p.get_cell_states().state(cell->neighbor(f)->active_cell_index()) ==
                  aortic::CellState::converted)
              continue; // interior face of L
            fv.reinit(cell, f);
            fv.get_function_values(p.get_solution(), v);
            fv.get_function_values(p.get_old_solution(), v_old);
            fv.get_function_gradients(p.get_solution(), g);
            for (unsigned int q = 0; q < face_quad.size(); ++q)
              {
                Tensor<2, 2> F;
                for (unsigned int i = 0; i < 2; ++i)
                  for (unsigned int j = 0; j < 2; ++j)
                    F[i][j] = (i == j) + g[q][2 + i][j];
                const Tensor<1, 2> n = determinant(F) * transpose(invert(F)) * fv.normal_vector(q);
                double vn = 0, dun = 0;
                for (unsigned int d = 0; d < 2; ++d)
                  {
                    vn += n[d] * v[q][d];
                    dun += n[d] * (v[q][2 + d] - v_old[q][2 + d]);
                  }
                out.net += vn * fv.JxW(q);
                out.gross += std::abs(vn) * fv.JxW(q);
                out.swept += std::abs(dun) * fv.JxW(q);
              }
          }
      }
    return out;
  }

  // (c) A closed false lumen: the rupturable layer converts for centres x <= 0.0255 m at
  // t = 0 (13 cells; the front moves 4.5 um per step and the next centre is 2 mm further, so
  // no cell converts later) and is enclosed by the flap, the outer wall and the fixed layer
  // end. The inflow is the paper's profile scaled by 0.1 (the full one folds this coarse
  // mesh's 0.1 mm layer within a few steps); the flap still moves 0.6 mm, six layer
  // thicknesses.
  // 1. Incompressibility, exactly: the constant is the first shape function of each cell's
  //    pressure space, so the sum of those rows over L is int_L J tr(grad v F^-1) dX =
  //    int_dL cof(F) N . v dS (Piola identity, cof(F) N continuous across faces). Hence
  //    |net| <= sqrt(13) |R| with |R| the residual norm Newton stopped at (Cauchy-Schwarz
  //    over the 13 rows), checked with the face integral at every step, with 1e-14 m^2/s
  //    for the round-off of the quadrature.
  // 2. The area A = int_L det F dX changes by the flux of du/dt through dL, which equals v
  //    there up to the theta-scheme's error in the kinematic relation and the alpha_u term
  //    that shares the interface rows: the area drift is bounded relative to the area the
  //    boundary sweeps, sum over the steps of int_dL |cof(F) N . (u - u_old)|. A compressible
  //    region drifts by a fraction of order one of that; measured here: see the output.
  int
  closed()
  {
    const double end   = 0.01; // s: ten steps
    const auto   zone  = std::string("rupturable_layer: x - 0.0255 - 0.0045*t");
    const auto   tight = std::string(); // the default Newton tolerances
    auto problem = make_problem(layered_channel::parameters(walls, "fluid", zone, end, tight, 0.1),
                                false, "rupture_closed");
    auto &p = *problem;
    const double dt = p.get_parameters().time.time_step;
    start_at_rest(p);
    const auto r0 =
      aortic::compute_rupture_functionals(p.get_mapping(), p.get_dof_handler(), p.get_cell_states(), p.get_solution());
    CHECK(r0.converted_cells == 13 && std::abs(r0.area_reference - 13 * 0.002 * 1e-4) < 1e-15,
          "13 layer cells converted, reference area 2.6e-6 m^2");
    double         swept = 0, drift = 0, worst_flux = 0, max_uy = 0;
    aortic::StateVector residual;
    Vector<double>      probe(5);
    for (unsigned int k = 1; k <= 10; ++k)
      {
        const double t = k * dt;
        p.convert_failed_cells(t);
        p.do_time_step(t - dt, t, p.get_parameters().time.theta_for(dt));
        const double R     = p.assemble_residual(p.get_solution(), residual);
        const Fluxes fl    = boundary_fluxes(p);
        const auto   r     =
          aortic::compute_rupture_functionals(p.get_mapping(), p.get_dof_handler(), p.get_cell_states(), p.get_solution());
        VectorTools::point_value(p.get_mapping(), p.get_dof_handler(), p.get_solution(), Point<2>(0.025, 0.02855),
                                 probe);
        swept += fl.swept;
        drift      = std::max(drift, std::abs(r.area_current - r0.area_current));
        max_uy     = std::max(max_uy, std::abs(probe[3]));
        worst_flux = std::max(worst_flux, std::abs(fl.net) / (std::sqrt(13.) * R + 1e-14));
        std::cout << "  t = " << t << " s: net flux " << fl.net << " m^2/s (gross " << fl.gross
                  << ", sqrt(13)|R| = " << std::sqrt(13.) * R << "), A - A0 = "
                  << r.area_current - r0.area_current << " m^2, swept " << swept
                  << " m^2, flap u_y = " << probe[3] << " m" << std::endl;
        CHECK(r.converted_cells == 13, "no further conversion");
      }
    std::cout << "  max |A - A0| = " << drift << " m^2 = " << drift / r0.area_reference
              << " of A0, " << drift / swept << " of the swept area " << swept << " m^2"
              << std::endl;
    CHECK(max_uy > 5e-4, "the flap moves more than 0.5 mm (the false lumen deforms)");
    CHECK(worst_flux <= 1., "no net flux out of the closed false lumen, to solver tolerance");
    CHECK(drift <= 0.01 * swept, "its area drifts by less than 1 % of the area its boundary sweeps");
    return 0;
  }

  // --------------------------------------------------------------------------------------
  // (d) Entry tear: the flap cell x in [0.024, 0.026] m fails with the layer (phi of the paper
  // at t = 0 converts every centre x <= 0.025 m), so the lumen connects with the false lumen
  // through it. The flux into the false lumen across the face between the tear cell and the
  // layer cell above it, relative to the moving face, is
  //   Q = int_face cof(F) N . (v - w) dS,   w = (u - u_old)/dt,  N = +e_y   [m^2/s],
  // positive when blood enters the false lumen. The test asserts Q > 0 in every step of the
  // first 2 ms of the paper's impulsive inflow (in the third step the flap's free end swings
  // into this coarse mesh's single layer cell above it, whose nodes then reach det F <= 0,
  // and the solver stops with mesh inversion), and, independently, through geometry, that the false
  // lumen (the layer's converted cells) has grown, A(t) > A(0): fluid that enters a closed
  // cavity must make room. (Both are signs; the sum of Q dt and Delta A agree only roughly
  // under these large steps, see the output: the balance of (c) holds with Q at the time
  // levels of the theta scheme, not with the end-of-step Q used here.)
  int
  tear()
  {
    const double end  = 0.002; // s: two steps
    const auto   zone = std::string("rupturable_layer, entry_tear: x - 0.0255 - 0.0045*t");
    auto         problem =
      make_problem(layered_channel::parameters(walls + ", entry_tear", "fluid", zone, end), true,
                   "rupture_tear");
    auto &p = *problem;
    const double dt = p.get_parameters().time.time_step;
    start_at_rest(p);
    CHECK(p.get_cell_states().n_converted() == 14, "13 layer cells and the tear cell convert at t = 0");

    // The tear cell and its face to the layer (face 3: y = top).
    DoFHandler<2>::active_cell_iterator tear_cell;
    for (const auto &cell : p.get_dof_handler().active_cell_iterators())
      if (cell->material_id() == material::entry_tear)
        tear_cell = cell;
    std::vector<types::global_dof_index> tear_dofs(p.get_fe().n_dofs_per_cell());
    tear_cell->get_dof_indices(tear_dofs);
    const QGauss<1>   face_quad(4);
    FEFaceValues<2>   fv(p.get_mapping(), p.get_fe(), face_quad,
                       update_values | update_gradients | update_JxW_values | update_normal_vectors);
    auto              layer_area = [&]() {
      return aortic::compute_rupture_functionals(p.get_mapping(), p.get_dof_handler(), p.get_cell_states(),
                                                 p.get_solution())
               .area_current -
             // the tear cell's own measure is not part of the false lumen (layer) here
             [&]() {
               const QGauss<2> quad(3);
               FEValues<2> fev(p.get_mapping(), p.get_fe(), quad, update_gradients | update_JxW_values);
               fev.reinit(tear_cell);
               double a = 0;
               for (unsigned int q = 0; q < quad.size(); ++q)
                 a += determinant(aortic::deformation_gradient_at(p.get_fe(), fev, q, p.get_solution(),
                                                                  tear_dofs)) *
                      fev.JxW(q);
               return a;
             }();
    };
    const double A0    = layer_area();
    double       volume_in = 0, min_Q = 1e300, max_Q = -1e300;
    std::vector<Vector<double>> v(face_quad.size(), Vector<double>(5)), v_old = v;
    const unsigned int n_steps = static_cast<unsigned int>(std::round(end / dt));
    for (unsigned int k = 1; k <= n_steps; ++k)
      {
        const double t = k * dt;
        p.convert_failed_cells(t);
        p.do_time_step(t - dt, t, p.get_parameters().time.theta_for(dt));
        fv.reinit(tear_cell, 3);
        fv.get_function_values(p.get_solution(), v);
        fv.get_function_values(p.get_old_solution(), v_old);
        double Q = 0;
        for (unsigned int q = 0; q < face_quad.size(); ++q)
          {
            const Tensor<2, 2> F = aortic::deformation_gradient_at(p.get_fe(), fv, q, p.get_solution(), tear_dofs);
            const Tensor<2, 2> cof = determinant(F) * transpose(invert(F));
            Tensor<1, 2>       rel;
            for (unsigned int d = 0; d < 2; ++d)
              rel[d] = v[q][d] - (v[q][2 + d] - v_old[q][2 + d]) / dt;
            Q += (cof * fv.normal_vector(q)) * rel * fv.JxW(q);
          }
        volume_in += Q * dt;
        min_Q = std::min(min_Q, Q);
        max_Q = std::max(max_Q, Q);
        std::cout << "  t = " << t << " s: Q = " << Q << " m^2/s, A - A0 = " << layer_area() - A0
                  << " m^2" << std::endl;
      }
    const double dA = layer_area() - A0;
    std::cout << "  int Q dt = " << volume_in << " m^2, Delta A = " << dA << " m^2, Q in ["
              << min_Q << ", " << max_Q << "] m^2/s" << std::endl;
    CHECK(min_Q > 0, "fluid enters the false lumen through the tear in every step (Q > 0)");
    CHECK(dA > 0, "the false lumen grows (Delta A > 0)");
    return 0;
  }
  // --------------------------------------------------------------------------------------
  // Time-step cuts: the layered channel with only the outer wall converted at t = 0 (the
  // flap then carries the impulsive paper inflow alone) does not converge in one step of
  // 1e-3 s; with cuts by 0.5 the step is done in sub-steps. After the first cut the step
  // keeps its reduced size to its end, so the result must equal, to solver tolerance (as
  // in (b): 1e-8 relative), a run with that time step from the start. With a floor that
  // forbids the needed cut, the run stops with a NewtonFailure naming the floor and writes
  // the last good state.
  int
  cuts()
  {
    const std::string zone = "outer_wall: -1";
    auto              cut  = make_problem(layered_channel::parameters(walls, "fluid", zone, 0.001),
                                    false, "rupture_cuts");
    cut->run();
    const auto n_cuts = column("rupture_cuts/statistics.txt", "time_step_cuts");
    CHECK(n_cuts.size() == 1 && n_cuts[0] >= 1, "the step needed " + std::to_string(n_cuts[0]) +
                                                  " cut(s), reported in the table");
    const double h = 1e-3 * std::pow(0.5, n_cuts[0]);
    auto         small =
      make_problem(layered_channel::parameters(walls, "fluid", zone, 0.001,
                                               "subsection Time\n  set Time step = " +
                                                 std::to_string(h) + "\nend\n"),
                   false, "rupture_cuts_small");
    small->run();
    const auto small_cuts = column("rupture_cuts_small/statistics.txt", "time_step_cuts");
    double     total      = 0;
    for (const double c : small_cuts)
      total += c;
    CHECK(total == 0, "the run with dt = " + std::to_string(h) + " s needs no cut");
    aortic::StateVector diff = cut->get_solution();
    diff -= small->get_solution();
    const double rel = diff.l2_norm() / small->get_solution().l2_norm();
    std::cout << "  |x_cut - x_small| / |x_small| = " << rel << std::endl;
    CHECK(rel < 1e-8, "the cut step equals the run with the cut time step");

    auto floor = make_problem(layered_channel::parameters(walls, "fluid", zone, 0.001,
                                                          "subsection Time\n  set Minimum time "
                                                          "step = " +
                                                            std::to_string(2 * h) + "\nend\n"),
                              false, "rupture_cuts_floor");
    std::filesystem::remove("rupture_cuts_floor/last_good.vtu");
    bool stopped = false;
    try
      {
        floor->run();
      }
    catch (const aortic::NewtonFailure &e)
      {
        stopped = std::string(e.what()).find("Time/Minimum time step") != std::string::npos;
        std::cout << "  (" << std::string(e.what()).substr(0, 60) << " ... "
                  << std::string(e.what()).substr(std::string(e.what()).find(" [after")) << ")"
                  << std::endl;
      }
    CHECK(stopped, "a floor above the needed step stops the run with a Newton failure naming it");
    CHECK(std::filesystem::exists("rupture_cuts_floor/last_good.vtu") &&
            std::filesystem::exists("rupture_cuts_floor/statistics.txt"),
          "the last good state and the table are written");
    return 0;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "whole")
    return whole();
  if (mode == "closed")
    return closed();
  if (mode == "tear")
    return tear();
  if (mode == "cuts")
    return cuts();
  std::cerr << "usage: test_rupture_physics whole|closed|tear|cuts" << std::endl;
  return 2;
}
