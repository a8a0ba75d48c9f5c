// Manufactured solutions for the FSI equations: the exact fields are template functions of
// the reference point, and the source terms are obtained from the *strong* form of the model (aortic/fsi.h) by
// nested forward AD (Sacado): the inner level gives gradients, the outer level the divergence
// of the stress. The strong-form stresses are written here again, independently of the
// solver's weak-form kernel, so that the test compares two separate derivations.
#pragma once

#include <aortic/fsi.h>

#include <deal.II/base/function.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <deal.II/lac/vector.h>

#include <Sacado.hpp>

#include <array>
#include <cmath>

namespace mms
{
  using Inner = Sacado::Fad::DFad<double>;
  using Outer = Sacado::Fad::DFad<Inner>;

  constexpr int dim = 2;

  /** Exact fields: v [m/s], u [m], p [Pa] as functions of X [m] and t [s]. */
  struct ExactSolution
  {
    virtual ~ExactSolution() = default;
    virtual std::array<Outer, dim> v(const std::array<Outer, dim> &X, double t) const = 0;
    virtual std::array<Outer, dim> u(const std::array<Outer, dim> &X, double t) const = 0;
    virtual Outer                  p(const std::array<Outer, dim> &X, double t) const = 0;
    /** Time derivatives (analytic), only needed for transient sources. */
    virtual std::array<double, dim> dv_dt(const dealii::Point<dim> &, double) const { return {0., 0.}; }
    virtual std::array<double, dim> du_dt(const dealii::Point<dim> &, double) const { return {0., 0.}; }
  };

  /** A solid with u = g(t) (0.05 X^2, 0.04 X Y) m and v = g'(t) (...), quadratic in X so
   *  that Q2 represents it exactly (the transient tests' errors are then the time
   *  discretisation's): g [1], g' [1/s] and g'' [1/s^2] as functions of t [s]. */
  struct QuadraticSolid : ExactSolution
  {
    double (*g)(double), (*dg)(double), (*d2g)(double);
    QuadraticSolid(double (*g)(double), double (*dg)(double), double (*d2g)(double))
      : g(g), dg(dg), d2g(d2g)
    {}
    std::array<Outer, dim>
    v(const std::array<Outer, dim> &X, double t) const override
    {
      return {dg(t) * 0.05 * X[0] * X[0], dg(t) * 0.04 * X[0] * X[1]};
    }
    std::array<Outer, dim>
    u(const std::array<Outer, dim> &X, double t) const override
    {
      return {g(t) * 0.05 * X[0] * X[0], g(t) * 0.04 * X[0] * X[1]};
    }
    Outer
    p(const std::array<Outer, dim> &X, double) const override
    {
      return 0. * X[0];
    }
    std::array<double, dim>
    dv_dt(const dealii::Point<dim> &X, double t) const override
    {
      return {d2g(t) * 0.05 * X[0] * X[0], d2g(t) * 0.04 * X[0] * X[1]};
    }
    std::array<double, dim>
    du_dt(const dealii::Point<dim> &X, double t) const override
    {
      return {dg(t) * 0.05 * X[0] * X[0], dg(t) * 0.04 * X[0] * X[1]};
    }
  };

  /** The fields, their gradients and second derivatives at one point. */
  struct Jet
  {
    std::array<Outer, dim> v, u;
    Outer                  p;
  };

  inline Jet
  evaluate(const ExactSolution &ex, const dealii::Point<dim> &P, const double t)
  {
    std::array<Outer, dim> X;
    for (int i = 0; i < dim; ++i)
      X[i] = Outer(dim, i, Inner(dim, i, P[i]));
    return {ex.v(X, t), ex.u(X, t), ex.p(X, t)};
  }

  // Gradient as Inner numbers (value = first derivative, .dx = second derivatives).
  inline std::array<std::array<Inner, dim>, dim>
  grad(const std::array<Outer, dim> &f)
  {
    std::array<std::array<Inner, dim>, dim> g;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        g[i][j] = f[i].dx(j);
    return g;
  }

  using M2 = std::array<std::array<Inner, dim>, dim>;

  inline M2
  mul(const M2 &a, const M2 &b)
  {
    M2 c;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        {
          c[i][j] = 0.;
          for (int k = 0; k < dim; ++k)
            c[i][j] += a[i][k] * b[k][j];
        }
    return c;
  }
  inline M2
  tr(const M2 &a)
  {
    M2 c;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        c[i][j] = a[j][i];
    return c;
  }

  /** Kinematics of the ALE map at a point: F, J, F^-1 (2D closed form). */
  struct Kinematics
  {
    M2    F, Finv;
    Inner J;
  };
  inline Kinematics
  kinematics(const std::array<Outer, dim> &u)
  {
    Kinematics k;
    const M2 gu = grad(u);
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        k.F[i][j] = gu[i][j] + (i == j ? 1. : 0.);
    k.J          = k.F[0][0] * k.F[1][1] - k.F[0][1] * k.F[1][0];
    k.Finv[0][0] = k.F[1][1] / k.J;
    k.Finv[1][1] = k.F[0][0] / k.J;
    k.Finv[0][1] = -k.F[0][1] / k.J;
    k.Finv[1][0] = -k.F[1][0] / k.J;
    return k;
  }

  /** Fluid first Piola stress J (-p I + rho nu (grad v F^-1 + F^-T grad v^T)) F^-T [Pa]. */
  inline M2
  fluid_P(const Jet &s, const Kinematics &k, const double rho_nu)
  {
    const M2 gv = grad(s.v);
    const M2 L  = mul(gv, k.Finv);
    M2       sigma;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        sigma[i][j] = rho_nu * (L[i][j] + L[j][i]) - (i == j ? s.p.val() : Inner(0.));
    M2 P = mul(sigma, tr(k.Finv));
    for (auto &row : P)
      for (auto &x : row)
        x *= k.J;
    return P;
  }

  /** St. Venant-Kirchhoff first Piola stress F (2 mu E + lambda tr E I) [Pa]. */
  inline M2
  solid_P(const Kinematics &k, const double mu, const double lambda)
  {
    M2 E = mul(tr(k.F), k.F);
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        E[i][j] = 0.5 * (E[i][j] - (i == j ? 1. : 0.));
    const Inner trE = E[0][0] + E[1][1];
    M2          S;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        S[i][j] = 2 * mu * E[i][j] + (i == j ? lambda * trE : Inner(0.));
    return mul(k.F, S);
  }

  inline dealii::Tensor<1, dim>
  divergence(const M2 &P)
  {
    dealii::Tensor<1, dim> d;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        d[i] += P[i][j].dx(j);
    return d;
  }

  struct FluidData
  {
    double rho, nu, alpha_u;
  };

  /** Momentum source of the fluid: rho J (dv/dt + grad v F^-1 (v - du/dt)) - div P. */
  inline dealii::Tensor<1, dim>
  fluid_momentum_source(const ExactSolution &ex, const FluidData &d, const dealii::Point<dim> &X,
                        const double t)
  {
    const Jet        s = evaluate(ex, X, t);
    const Kinematics k = kinematics(s.u);
    const auto       dP = divergence(fluid_P(s, k, d.rho * d.nu));
    const auto       dv = ex.dv_dt(X, t), du = ex.du_dt(X, t);
    dealii::Tensor<1, dim> f;
    const M2               gv = grad(s.v);
    for (int i = 0; i < dim; ++i)
      {
        double conv = 0;
        for (int j = 0; j < dim; ++j)
          for (int m = 0; m < dim; ++m)
            conv += gv[i][j].val() * k.Finv[j][m].val() * (s.v[m].val().val() - du[m]);
        f[i] = d.rho * k.J.val() * (dv[i] + conv) - dP[i];
      }
    return f;
  }

  /** div(J F^-1 v), the incompressibility source. */
  inline double
  fluid_mass_source(const ExactSolution &ex, const dealii::Point<dim> &X, const double t)
  {
    const Jet        s = evaluate(ex, X, t);
    const Kinematics k = kinematics(s.u);
    // Directly as a divergence of J F^-1 v (not through the Piola identity the solver uses).
    double div = 0;
    for (int j = 0; j < dim; ++j)
      {
        Inner w = 0.;
        for (int m = 0; m < dim; ++m)
          w += k.J * k.Finv[j][m] * s.v[m].val();
        div += w.dx(j);
      }
    return div;
  }

  /** -div(alpha_u J^-1 grad u), the mesh-motion source. */
  inline dealii::Tensor<1, dim>
  mesh_source(const ExactSolution &ex, const FluidData &d, const dealii::Point<dim> &X,
              const double t)
  {
    const Jet        s  = evaluate(ex, X, t);
    const Kinematics k  = kinematics(s.u);
    M2               gu = grad(s.u);
    for (auto &row : gu)
      for (auto &x : row)
        x = d.alpha_u * x / k.J;
    return -divergence(gu);
  }

  /**
   * Outlet traction of the exact solution: P N, or with the do-nothing correction
   * (P - rho nu J F^-T grad v^T F^-T) N (the natural condition of the corrected weak form).
   */
  inline dealii::Tensor<1, dim>
  fluid_outflow_traction(const ExactSolution &ex, const FluidData &d, const dealii::Point<dim> &X,
                         const double t, const dealii::Tensor<1, dim> &N, const bool do_nothing)
  {
    const Jet        s  = evaluate(ex, X, t);
    const Kinematics k  = kinematics(s.u);
    const M2         P  = fluid_P(s, k, d.rho * d.nu);
    const M2         FiT = tr(k.Finv);
    const M2         C  = mul(mul(FiT, tr(grad(s.v))), FiT);
    dealii::Tensor<1, dim> h;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        h[i] += (P[i][j].val() - (do_nothing ? d.rho * d.nu * (k.J * C[i][j]).val() : 0.)) * N[j];
    return h;
  }

  struct SolidData
  {
    double rho, mu, lambda;
  };

  /** Solid momentum source rho_s dv/dt - div(F Sigma). */
  inline dealii::Tensor<1, dim>
  solid_momentum_source(const ExactSolution &ex, const SolidData &d, const dealii::Point<dim> &X,
                        const double t)
  {
    const Jet  s  = evaluate(ex, X, t);
    const auto dP = divergence(solid_P(kinematics(s.u), d.mu, d.lambda));
    const auto dv = ex.dv_dt(X, t);
    dealii::Tensor<1, dim> f;
    for (int i = 0; i < dim; ++i)
      f[i] = d.rho * dv[i] - dP[i];
    return f;
  }

  inline dealii::Tensor<1, dim>
  solid_traction(const ExactSolution &ex, const SolidData &d, const dealii::Point<dim> &X,
                 const double t, const dealii::Tensor<1, dim> &N)
  {
    const Jet s = evaluate(ex, X, t);
    const M2  P = solid_P(kinematics(s.u), d.mu, d.lambda);
    dealii::Tensor<1, dim> h;
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        h[i] += P[i][j].val() * N[j];
    return h;
  }

  /** The exact solution as a deal.II function with the solver's 2 dim + 1 components. */
  class AsFunction : public dealii::Function<dim>
  {
  public:
    explicit AsFunction(const ExactSolution &ex)
      : dealii::Function<dim>(2 * dim + 1)
      , ex(ex)
    {}
    void
    vector_value(const dealii::Point<dim> &P, dealii::Vector<double> &values) const override
    {
      const Jet s = evaluate(ex, P, this->get_time());
      for (int i = 0; i < dim; ++i)
        {
          values[i]       = s.v[i].val().val();
          values[dim + i] = s.u[i].val().val();
        }
      values[2 * dim] = s.p.val().val();
    }
    double
    value(const dealii::Point<dim> &P, const unsigned int c) const override
    {
      dealii::Vector<double> v(2 * dim + 1);
      vector_value(P, v);
      return v[c];
    }

  private:
    const ExactSolution &ex;
  };

  /** The momentum source and the boundary traction that make @p ex a solution of the
   *  solid's equations (@p ex and @p d must outlive them); the caller names the traction's
   *  boundaries. */
  inline aortic::ExtraSources<dim>
  solid_sources(const ExactSolution &ex, const SolidData &d)
  {
    aortic::ExtraSources<dim> sources;
    sources.momentum = [&ex, &d](const dealii::Point<dim> &X, double t) {
      return solid_momentum_source(ex, d, X, t);
    };
    sources.traction = [&ex, &d](const dealii::Point<dim> &X, double t,
                                 const dealii::Tensor<1, dim> &N) {
      return solid_traction(ex, d, X, t, N);
    };
    return sources;
  }
} // namespace mms
