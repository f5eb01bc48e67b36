// The named phases of the coupled step (MODEL.md §7) on ten particles: exact momentum exchange,
// the printed element-force form, free fall, deposited volume, the pitching couple.
#include <matchstick/coupling/feed.hpp>
#include <matchstick/coupling/phases.hpp>

#include <catch2/catch.hpp>

#include <bit>
#include <cstdint>

using namespace matchstick;
using namespace matchstick::coupling;

namespace {
constexpr double round_off = 1e-12;

struct Ten {
  StructuredGrid grid{5, 5, 30, 0.5, 0.5, 3.0};
  CylinderParticles P;
  std::vector<Vec3> u_cells;
  std::vector<double> phi_cells;
  explicit Ten(double phi = 1.0) {
    FeedParams f;
    f.h_feed = 2.5;
    for (std::uint32_t n = 0; n < 10; ++n) {
      feed_new(P, f, 99, n, n);
      P.u_w[n] = Vec3(0.1 * n, -0.2, 0.3 * n - 1.0);
    }
    u_cells.resize(grid.cells());
    phi_cells.assign(grid.cells(), phi);
    for (std::size_t c = 0; c < grid.cells(); ++c) {
      const Vec3 x = grid.centre(grid.cell(c));
      u_cells[c] = Vec3(0.3 * x.y(), -0.2 * x.x(), 5.0 + x.x() - 2.0 * x.y()); // sheared
    }
  }
};
} // namespace

TEST_CASE("element forces sum to the wrench and the deposit gives the gas exactly minus it") {
  Ten t;
  CouplingWorkspace ws;
  interpolate_gas(t.grid, t.u_cells, t.phi_cells, t.P, ws);
  element_forces(ElementForceForm<HolzerSommerfeldDrag>{}, Gas{}, t.P, ws);
  Vec3 F_sum = Vec3::Zero();
  for (std::size_t n = 0; n < 10; ++n) {
    Vec3 F_el = Vec3::Zero(), M_el = Vec3::Zero();
    for (int i = 0; i < n_elements; ++i) {
      const std::size_t e = n * n_elements + static_cast<std::size_t>(i);
      F_el += ws.element_force(e);
      M_el += (ws.x_el[e] - t.P.x_w[n]).cross(ws.element_force(e));
    }
    CHECK((F_el - ws.wrench[n].F).norm() <= round_off * F_el.norm());
    CHECK((M_el - ws.wrench[n].M).norm() <= 1e-10 * (M_el.norm() + 1e-12));
    // the gas pushes the cylinders up (slip ≈ 5 m/s upward)
    CHECK(ws.wrench[n].F.z() > 0.0);
    F_sum += ws.wrench[n].F;
  }
  CouplingAccumulator acc;
  acc.resize(t.grid.cells());
  const double dt = 1e-3;
  deposit_exchange(acc, t.grid, ws, t.P.size(), dt);
  Vec3 gas = Vec3::Zero();
  for (std::size_t c = 0; c < t.grid.cells(); ++c)
    gas += acc.f_sg(c, dt, t.grid.cell_volume()) * t.grid.cell_volume() * dt;
  CHECK((gas + F_sum * dt).norm() <= round_off * F_sum.norm() * dt);
  CHECK((total_element_impulse(acc) - F_sum * dt).norm() <= round_off * F_sum.norm() * dt);
}

TEST_CASE("the printed element force is phi_s times the sound one") {
  Ten t(0.9);
  CouplingWorkspace a, b;
  interpolate_gas(t.grid, t.u_cells, t.phi_cells, t.P, a);
  interpolate_gas(t.grid, t.u_cells, t.phi_cells, t.P, b);
  element_forces(ElementForceForm<FanDrag>{{}, false}, Gas{}, t.P, a);
  element_forces(ElementForceForm<FanDrag>{{}, true}, Gas{}, t.P, b);
  for (std::size_t n = 0; n < 10; ++n)
    CHECK((b.wrench[n].F - 0.1 * a.wrench[n].F).norm() <= 1e-12 * a.wrench[n].F.norm());
}

TEST_CASE("advance_bodies: free fall without forces is exact for RK4") {
  Ten t;
  const CylinderParticles P0 = t.P;
  std::vector<Wrench> w(10);
  const double dt = 1e-3;
  advance_bodies(t.P, w, dt);
  for (std::size_t n = 0; n < 10; ++n) {
    CHECK((t.P.u_w[n] - (P0.u_w[n] + gravity() * dt)).norm() < 1e-15);
    CHECK((t.P.x_w[n] - (P0.x_w[n] + P0.u_w[n] * dt + 0.5 * gravity() * dt * dt)).norm() < 1e-15);
  }
}

TEST_CASE("deposit_volume: the cells hold the particles' volume") {
  Ten t;
  CouplingAccumulator acc;
  acc.resize(t.grid.cells());
  deposit_volume(acc, t.grid, t.P);
  double V = 0, V_exact = 0;
  for (double v : acc.V_s) V += v;
  for (std::size_t n = 0; n < 10; ++n) V_exact += 0.25 * pi * t.P.d[n] * t.P.d[n] * t.P.L[n];
  CHECK(V == Approx(V_exact).epsilon(round_off));
}

TEST_CASE("the pitching torque adds a couple, not a force, and turns the axis broadside") {
  StructuredGrid grid(1, 1, 1, 1.0, 1.0, 1.0);
  CylinderParticles P;
  // axis at 45 deg in the x-z plane, at rest, in a uniform 5 m/s upward gas
  P.add(Vec3(0.5, 0.5, 0.5), Vec3::Zero(), Quat(Eigen::AngleAxisd(pi / 4, Vec3::UnitY())),
        Vec3::Zero(), 0.004, 0.032, 600, 0);
  std::vector<Vec3> u(1, Vec3(0, 0, 5));
  std::vector<double> phi(1, 1.0);
  CouplingWorkspace a, b;
  interpolate_gas(grid, u, phi, P, a);
  interpolate_gas(grid, u, phi, P, b);
  element_forces(ElementForceForm<HolzerSommerfeldDrag>{}, Gas{}, P, a);
  element_forces(ElementForceForm<HolzerSommerfeldDrag>{}, Gas{}, P, b,
                 PitchingExtra<MunkPitchingTorque>{{}, &P, Gas{}});
  CHECK((a.wrench[0].F - b.wrench[0].F).norm() == 0.0);
  CHECK(a.wrench[0].M.norm() < 1e-15); // uniform flow: element drag has no pitching moment
  const Vec3 M = b.wrench[0].M;
  CHECK(M.norm() > 0.0);
  // dp/dt = ω × p with ω along M must increase |p × ŵ| (towards broadside)
  const Vec3 p = P.axis(0), w(0, 0, 1);
  const Vec3 dp = M.cross(p);
  CHECK(dp.dot(w) * p.dot(w) < 0.0);
}

namespace {
bool same_bits(const Vec3& a, const Vec3& b) {
  for (int k = 0; k < 3; ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}
bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
} // namespace

/// Whether cylinder_drag() will bind the form to each cylinder.
template <class F>
concept Binds = requires(const F& f) {
  f.bind_cylinder(1.0, 1.0);
};

TEST_CASE("element forces with the laws bound per cylinder are bitwise the unbound ones") {
  static_assert(Binds<ElementForceForm<HolzerSommerfeldDrag>>);
  static_assert(Binds<ElementForceForm<CrossFlowDrag>>);
  static_assert(!Binds<ElementForceForm<FanDrag>>);
  static_assert(!Binds<ElementForceForm<NoBind<HolzerSommerfeldDrag>>>);
  for (const double phi : {1.0, 0.97, 0.7}) {
    Ten t(phi);
    // mixed shapes (the per-thread caches miss and hit), RT 1 to RT 12, one disc-like
    for (std::size_t n = 0; n < t.P.size(); ++n)
      t.P.L[n] = t.P.d[n] * (n % 4 == 3 ? 0.5 : 1.0 + 1.3 * (n % 9));
    for (const bool printed : {false, true}) {
      CouplingWorkspace a, b;
      interpolate_gas(t.grid, t.u_cells, t.phi_cells, t.P, a);
      interpolate_gas(t.grid, t.u_cells, t.phi_cells, t.P, b);
      const auto compare = [&](const char* what) {
        INFO(what << ", phi_g = " << phi << ", printed = " << printed);
        for (std::size_t n = 0; n < t.P.size(); ++n) {
          CHECK(same_bits(a.wrench[n].F, b.wrench[n].F));
          CHECK(same_bits(a.wrench[n].M, b.wrench[n].M));
          for (int i = 0; i < n_elements; ++i) {
            const std::size_t e = n * n_elements + static_cast<std::size_t>(i);
            CHECK(same_bits(a.drag_el[e].Sp, b.drag_el[e].Sp));
            CHECK(same_bits(a.drag_el[e].Su, b.drag_el[e].Su));
          }
        }
      };
      element_forces(ElementForceForm<HolzerSommerfeldDrag>{{}, printed}, Gas{}, t.P, a,
                     PitchingExtra<MunkPitchingTorque>{{}, &t.P, Gas{}});
      element_forces(ElementForceForm<NoBind<HolzerSommerfeldDrag>>{{}, printed}, Gas{}, t.P, b,
                     PitchingExtra<NoBindTorque<MunkPitchingTorque>>{{}, &t.P, Gas{}});
      compare("Hölzer–Sommerfeld + Munk");
      element_forces(ElementForceForm<CrossFlowDrag>{{}, printed}, Gas{}, t.P, a);
      element_forces(ElementForceForm<NoBind<CrossFlowDrag>>{{}, printed}, Gas{}, t.P, b);
      compare("cross-flow");
    }
  }
}
