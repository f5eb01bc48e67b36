// Tests of matchstick/coupling/solids_field.hpp: the particle-scale solid fraction on the fine
// deposition grid (exact volume conservation onto the fine and the gas cells, the interpolant's
// gradient against finite differences, the local mean velocity), and the MP-PIC packing
// correction (an isolated cylinder is untouched; one entering a packed region is stopped with
// at most the restitution's rebound relative to the local mean; one leaving is untouched).
#include "population_support.hpp"
#include "threads_support.hpp"

#include <matchstick/core/random.hpp>
#include <matchstick/coupling/particle_order.hpp>
#include <matchstick/coupling/solids_field.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace matchstick;
using namespace matchstick::coupling;

namespace {
const StructuredGrid gas_grid(5, 5, 30, 0.5, 0.5, 3.0); // the paper's

/// 5000 cylinders squeezed into the bottom 0.15 m: a bed, most elements in a few gas cells.
population_support::Population squeezed_bed() {
  population_support::Population pop(gas_grid, 5000, 3);
  for (std::size_t n = 0; n < pop.P.size(); ++n) pop.P.x_w[n].z() *= 0.05;
  return pop;
}
} // namespace

TEST_CASE("solids field: volume is conserved onto the fine and the gas cells", "[solids_field]") {
  SolidsField f(gas_grid, {4, 4, 25});
  CHECK(f.grid().nx() == 20);
  CHECK(f.grid().nz() == 750);
  CHECK(f.grid().spacing().z() == Approx(0.004));
  RandomStream rng(7, 1, 0);
  double V_total = 0.0;
  for (int e = 0; e < 5000; ++e) {
    // the bottom 0.3 m, walls included (weights pile up in wall cells there)
    const Vec3 x(rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.3));
    const double V = rng.uniform(1e-8, 5e-8);
    f.deposit(x, V, Vec3(0, 0, 1));
    V_total += V;
  }
  double fine_sum = 0.0;
  for (std::size_t c = 0; c < f.grid().cells(); ++c) fine_sum += f.cell_volume_of_solid(c);
  CHECK(fine_sum == Approx(V_total).epsilon(1e-12));
  std::vector<double> V_s;
  f.restrict_volume(V_s);
  REQUIRE(V_s.size() == gas_grid.cells());
  double coarse_sum = 0.0;
  for (double v : V_s) coarse_sum += v;
  CHECK(coarse_sum == Approx(V_total).epsilon(1e-12));
  // each gas cell holds exactly its own fine cells (cell (2, 3, 1) by hand)
  double own = 0.0;
  for (int k = 25; k < 50; ++k)
    for (int j = 12; j < 16; ++j)
      for (int i = 8; i < 12; ++i) own += f.cell_volume_of_solid(f.grid().index(i, j, k));
  CHECK(V_s[gas_grid.index(2, 3, 1)] == Approx(own).epsilon(1e-14));
  // clear() forgets everything it touched
  f.clear();
  CHECK(f.touched() == 0);
  std::size_t nonzero = 0;
  for (std::size_t c = 0; c < f.grid().cells(); ++c) nonzero += f.cell_volume_of_solid(c) != 0.0;
  CHECK(nonzero == 0);
}

TEST_CASE("solids field: the parallel deposition of a population is the serial one, bit for bit",
          "[solids_field]") {
  // 5000 cylinders squeezed into the bottom 0.15 m (a bed: most elements in a few gas cells),
  // deposited element by element with deposit() and with deposit_cylinders on 1, 2 and 3 threads;
  // in the feed's order and sorted by the centroids' fine cells, as the Riser keeps them (there
  // each band scans only the short run of records that can reach it)
  threads_test::ThreadsGuard guard;
  const population_support::Population pop = squeezed_bed();
  constexpr int N = 10;
  const HarrisCrightonStress stress{};
  CylinderParticles sorted = pop.P;
  {
    ParticleOrder order;
    REQUIRE(order.compute(sorted, SolidsField(gas_grid, {4, 4, 25}).grid()));
    order.permute(sorted);
  }
  for (const CylinderParticles* P : {&pop.P, static_cast<const CylinderParticles*>(&sorted)}) {
    CAPTURE(P == &sorted);
    threads_test::set_threads(1);
    SolidsField serial(gas_grid, {4, 4, 25});
    for (std::size_t n = 0; n < P->size(); ++n) {
      const GaussLegendreCylinder<N> cyl(P->d[n], P->L[n]);
      const Vec3 p = P->axis(n), w = P->omega_w(n);
      for (int i = 0; i < N; ++i)
        serial.deposit(P->x_w[n] + cyl.a(i) * p, cyl.V(i),
                       cyl.element_velocity(i, P->u_w[n], w, p));
    }
    const double phi_max = serial.finish(stress);
    CHECK(phi_max > 0.3); // a bed, not a dilute cloud
    std::vector<double> V_serial;
    serial.restrict_volume(V_serial);
    RandomStream rng(5, 0, 0);
    std::vector<Vec3> probe;
    for (int m = 0; m < 2000; ++m)
      probe.emplace_back(rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.16));
    for (int threads : {1, 2, 3}) {
      CAPTURE(threads);
      threads_test::set_threads(threads);
      SolidsField f(gas_grid, {4, 4, 25});
      CHECK(deposit_cylinders<N>(f, *P, SolidsMoments::full, stress) == phi_max);
      CHECK(f.touched() == serial.touched());
      std::size_t differ = 0;
      for (std::size_t c = 0; c < f.grid().cells(); ++c)
        differ += f.cell_volume_of_solid(c) != serial.cell_volume_of_solid(c) ||
                  f.tau(c) != serial.tau(c);
      CHECK(differ == 0);
      for (const Vec3& x : probe) {
        const SolidsSample a = f.sample(x), b = serial.sample(x);
        differ += a.u_mean != b.u_mean || a.grad_tau != b.grad_tau || a.phi_s != b.phi_s;
      }
      CHECK(differ == 0);
      std::vector<double> V_s;
      f.restrict_volume(V_s);
      CHECK(V_s == V_serial);
      // the volume alone: the same volumes, no velocity moments, no stress
      CHECK(deposit_cylinders<N>(f, *P, SolidsMoments::volume, stress) == phi_max);
      for (std::size_t c = 0; c < f.grid().cells(); ++c)
        differ += f.cell_volume_of_solid(c) != serial.cell_volume_of_solid(c) || f.tau(c) != 0.0;
      for (const Vec3& x : probe) differ += f.sample(x).u_mean != Vec3::Zero();
      CHECK(differ == 0);
    }
  }
}

TEST_CASE("solids field: φs, ∇φs and ∇τ of the interpolant", "[solids_field]") {
  SolidsField f(gas_grid, {4, 4, 25});
  RandomStream rng(11, 2, 0);
  for (int e = 0; e < 400; ++e) {
    const Vec3 x(rng.uniform(0.1, 0.2), rng.uniform(0.2, 0.3), rng.uniform(0.01, 0.05));
    f.deposit(x, 2e-7, Vec3(rng.uniform(-1, 1), 0.0, 1.0));
  }
  HarrisCrightonStress stress;
  const double phi_max = f.finish(stress);
  CHECK(phi_max > 0.0);
  CHECK(f.max_phi_s() == phi_max);
  // gradients against central differences of the interpolants, at points off the cell planes
  for (int t = 0; t < 50; ++t) {
    const Vec3 x(rng.uniform(0.09, 0.21), rng.uniform(0.19, 0.31), rng.uniform(0.006, 0.054));
    const SolidsSample s = f.sample(x);
    CHECK(s.phi_s == Approx(f.phi_s(x)).epsilon(1e-12));
    for (int a = 0; a < 3; ++a) {
      const double h = 1e-7;
      Vec3 xp = x, xm = x;
      xp[a] += h;
      xm[a] -= h;
      const double fd_phi = (f.phi_s(xp) - f.phi_s(xm)) / (2 * h);
      const double fd_tau_p = f.sample(xp).grad_tau[a], fd_tau_m = f.sample(xm).grad_tau[a];
      CHECK(s.grad_phi[a] == Approx(fd_phi).epsilon(1e-5).margin(1e-6));
      // the τ gradient is piecewise constant along its own axis: both sides agree off the planes
      CHECK(fd_tau_p == Approx(fd_tau_m).epsilon(1e-6).margin(1e-9));
    }
  }
  // a field of one velocity has that mean velocity everywhere particles are
  SolidsField g(gas_grid, {4, 4, 25});
  const Vec3 first(0.25, 0.25, 0.15);
  g.deposit(first, 1e-7, Vec3(0.3, -0.2, 1.5));
  for (int e = 0; e < 100; ++e)
    g.deposit(Vec3(rng.uniform(0.2, 0.3), rng.uniform(0.2, 0.3), rng.uniform(0.14, 0.16)), 1e-7,
              Vec3(0.3, -0.2, 1.5));
  const SolidsSample s = g.sample(first);
  REQUIRE(s.weight_volume > 0.0);
  CHECK(s.u_mean.x() == Approx(0.3).epsilon(1e-12));
  CHECK(s.u_mean.y() == Approx(-0.2).epsilon(1e-12));
  CHECK(s.u_mean.z() == Approx(1.5).epsilon(1e-12));
  // no particles near: zero, not NaN
  const SolidsSample empty = g.sample(Vec3(0.25, 0.25, 2.5));
  CHECK(empty.phi_s == 0.0);
  CHECK(empty.u_mean.norm() == 0.0);
}

namespace {
/// One RT 8 cylinder lying flat at x moving at u.
void add_cylinder(CylinderParticles& P, const Vec3& x, const Vec3& u, std::uint32_t id) {
  P.add(x, u, Quat(Eigen::AngleAxisd(0.5 * pi, Vec3::UnitX())), Vec3::Zero(), 0.004, 0.032, 600.0,
        id);
}

/// 700 cylinders at rest packed past φ_cp in 0.10 < z < 0.12 over a 0.1 m square (ids 0–699);
/// returns the next id.
std::uint32_t packed_slab(CylinderParticles& P) {
  RandomStream rng(3, 4, 0);
  std::uint32_t id = 0;
  while (P.size() < 700)
    add_cylinder(P, Vec3(rng.uniform(0.2, 0.3), rng.uniform(0.2, 0.3), rng.uniform(0.1, 0.12)),
                 Vec3::Zero(), id++);
  return id;
}

/// `count` cylinders at rest, uniformly at random in the box [lo, hi] (stream `seed`), ids from
/// `id`; returns the next id.
std::uint32_t add_at_rest(CylinderParticles& P, std::size_t count, const Vec3& lo, const Vec3& hi,
                          std::uint64_t seed, std::uint32_t id) {
  RandomStream rng(seed, seed + 1, 0);
  for (const std::size_t end = P.size() + count; P.size() < end;)
    add_cylinder(
        P,
        Vec3(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z())),
        Vec3::Zero(), id++);
  return id;
}

/// One packing correction of all of P with the reaction (dt 1 ms, e 0.5), on one thread, from a
/// fresh deposit on the paper's grid refined 4 × 4 × 25: the cylinders before it, the
/// correction's counters and its reaction workspace (reaction.du: each corrected cylinder's
/// change).
struct CorrectedWithReaction {
  CylinderParticles before;
  SolidsField field{gas_grid, {4, 4, 25}};
  PackingReaction reaction;
  PackingStats st;
};
CorrectedWithReaction correct_with_reaction(CylinderParticles& P) {
  const HarrisCrightonStress stress;
  threads_test::ThreadsGuard guard;
  threads_test::set_threads(1);
  CorrectedWithReaction out;
  deposit_cylinders<10>(out.field, P, SolidsMoments::full, stress);
  out.before = P;
  out.st = apply_packing_correction<10>(P, 0, P.size(), out.field, stress, 1e-3, 0.5, 1e-3, nullptr,
                                        &out.reaction);
  return out;
}
} // namespace

TEST_CASE("packing correction: isolated, entering and leaving a packed bed", "[solids_field]") {
  HarrisCrightonStress stress;
  const double dt = 1e-3, e = 0.5;
  {
    // an isolated cylinder is its own mean: nothing happens
    CylinderParticles P;
    add_cylinder(P, Vec3(0.25, 0.25, 1.0), Vec3(0.1, 0.0, -2.0), 0);
    SolidsField f(gas_grid, {4, 4, 25});
    // the correction reads the deposition's element records: without them it refuses
    CHECK_THROWS_AS(apply_packing_correction<10>(P, 0, 1, f, stress, dt, e), std::invalid_argument);
    deposit_cylinders<10>(f, P, SolidsMoments::full, stress); // the records the correction reads
    const PackingStats st = apply_packing_correction<10>(P, 0, 1, f, stress, dt, e);
    CHECK(st.corrected == 0);
    CHECK(P.u_w[0] == Vec3(0.1, 0.0, -2.0));
  }
  // a packed slab at rest (φs > φ_cp) in 0.10 < z < 0.12 over a 0.1 m square, and a probe
  // cylinder just above it falling into it, or rising out of it
  for (const double uz : {-1.0, +1.0}) {
    CylinderParticles P;
    RandomStream rng(3, 4, 0);
    std::uint32_t id = 0;
    while (P.size() < 700)
      add_cylinder(P, Vec3(rng.uniform(0.2, 0.3), rng.uniform(0.2, 0.3), rng.uniform(0.1, 0.12)),
                   Vec3::Zero(), id++);
    const std::size_t probe = P.size();
    add_cylinder(P, Vec3(0.25, 0.25, 0.123), Vec3(0, 0, uz), id++);
    SolidsField f(gas_grid, {4, 4, 25});
    deposit_cylinders<10>(f, P, SolidsMoments::full, stress);
    REQUIRE(f.max_phi_s() > stress.params.phi_cp);
    const SolidsSample s = f.sample(P.x_w[probe]);
    const double u_mean = s.u_mean.z();
    const double before = P.u_w[probe].z() - u_mean;
    const Vec3 x_before = P.x_w[probe];
    apply_packing_correction<10>(P, probe, probe + 1, f, stress, dt, e);
    const double after = P.u_w[probe].z() - u_mean;
    if (uz < 0) {
      // entering: stopped, and the rebound is at most e times the approach (relative to ū)
      CHECK(after > before);
      CHECK(after <= -e * before + 1e-12);
      CHECK(P.x_w[probe].z() - x_before.z() == Approx(dt * (P.u_w[probe].z() - uz)).margin(1e-15));
    } else {
      // leaving the packing: untouched
      CHECK(P.u_w[probe].z() == uz);
    }
  }
}

TEST_CASE("packing correction with the reaction: the momentum a cylinder loses goes to the "
          "cylinders around it, for any thread count",
          "[solids_field]") {
  // the packed slab at rest (0.10 < z < 0.12, far from every wall) and three probes falling into
  // it from above: the corrections stop them, and with the reaction the slab's cylinders take the
  // momentum they lost (Newton's third law: the stress is the contact force of the neighbours)
  HarrisCrightonStress stress;
  const double dt = 1e-3, e = 0.5;
  const auto build = [](CylinderParticles& P) {
    std::uint32_t id = packed_slab(P);
    for (const double x : {0.23, 0.25, 0.27})
      add_cylinder(P, Vec3(x, 0.25, 0.119), Vec3(0.1, 0, -1.0), id++);
  };
  const auto momentum = [](const CylinderParticles& P) {
    Vec3 m = Vec3::Zero();
    for (std::size_t n = 0; n < P.size(); ++n) m += P.mass[n].m * P.u_w[n];
    return m;
  };
  threads_test::ThreadsGuard guard;
  threads_test::set_threads(1); // the baseline on one thread; 2 and 3 below
  CylinderParticles lost, kept;
  build(lost);
  build(kept);
  const Vec3 m0 = momentum(lost);
  SolidsField f(gas_grid, {4, 4, 25});
  deposit_cylinders<10>(f, lost, SolidsMoments::full, stress);
  REQUIRE(f.max_phi_s() > stress.params.phi_cp);
  apply_packing_correction<10>(lost, 0, lost.size(), f, stress, dt, e);
  PackingReaction reaction;
  apply_packing_correction<10>(kept, 0, kept.size(), f, stress, dt, e, 1e-3, nullptr, &reaction);
  const Vec3 dm_lost = momentum(lost) - m0, dm_kept = momentum(kept) - m0;
  const double m_probe = lost.mass[700].m;
  INFO("momentum change without the reaction " << dm_lost.transpose() << ", with "
                                               << dm_kept.transpose() << " kg m/s");
  // without the reaction the corrections add momentum: the probes' stop, upwards
  REQUIRE(dm_lost.z() > 0.5 * m_probe);
  // with it the sum is unchanged to round-off
  CHECK(dm_kept.norm() <= 1e-12 * dm_lost.norm() + 1e-15);
  // the probes are still stopped (their own share of the reaction is small: they are a few of
  // the cylinders in their cells), and the slab under them is pushed down
  for (std::size_t n = 700; n < 703; ++n) {
    CHECK(kept.u_w[n].z() > -1.0 + 0.5 * (lost.u_w[n].z() + 1.0));
    CHECK(kept.u_w[n].z() == Approx(lost.u_w[n].z()).margin(0.05 * (lost.u_w[n].z() + 1.0)));
  }
  double slab_z = 0.0;
  for (std::size_t n = 0; n < 700; ++n) slab_z += kept.mass[n].m * kept.u_w[n].z();
  CHECK(slab_z < -0.5 * m_probe);
  // the same for any thread count, bit for bit
  for (const int t : {2, 3}) {
    threads_test::set_threads(t);
    CylinderParticles again;
    build(again);
    apply_packing_correction<10>(again, 0, again.size(), f, stress, dt, e, 1e-3, nullptr,
                                 &reaction);
    for (std::size_t n = 0; n < again.size(); ++n) {
      CHECK(again.u_w[n] == kept.u_w[n]);
      CHECK(again.x_w[n] == kept.x_w[n]);
    }
  }
  // with a kernel (a diffused field) the shares use the deposit before its diffusion: still
  // conserved
  SolidsField fk(gas_grid, {4, 4, 25});
  fk.set_kernel({0.02, 0.02, 0.004});
  REQUIRE(fk.smoothing());
  CylinderParticles smooth;
  build(smooth);
  deposit_cylinders<10>(fk, smooth, SolidsMoments::full, stress);
  apply_packing_correction<10>(smooth, 0, smooth.size(), fk, stress, dt, e, 1e-3, nullptr,
                               &reaction);
  const Vec3 dm_smooth = momentum(smooth) - m0;
  CHECK(dm_smooth.norm() <= 1e-12 * dm_lost.norm() + 1e-15);
  CHECK(smooth.u_w[701].z() > -1.0);
  // parcels of W = 2: the records carry W V, a parcel's momentum is W m u; still conserved
  SolidsField fw(gas_grid, {4, 4, 25});
  CylinderParticles parcels;
  build(parcels);
  deposit_cylinders<10>(fw, parcels, SolidsMoments::full, stress, 2.0);
  apply_packing_correction<10>(parcels, 0, parcels.size(), fw, stress, dt, e, 1e-3, nullptr,
                               &reaction);
  CHECK((momentum(parcels) - m0).norm() <= 1e-12 * dm_lost.norm() + 1e-15);
  CHECK(parcels.u_w[701].z() > -1.0);
}

TEST_CASE("packing correction with the reaction: the reaction goes to the packing pressed on, "
          "not to the corrected cylinder's own layer",
          "[solids_field]") {
  // the packed slab at rest (0.10 < z < 0.12), a loose layer at rest on it (60 cylinders at
  // z = 0.123) and three probes among them falling into the slab. The fine layers are 4 mm:
  // an element at 0.123 has CIC weight 3/4 on layer 30 (centre 0.122) and 1/4 on layer 31, so
  // its nearest cell is in layer 30, and one fine cell on, down, is layer 29. Only the slab's
  // elements (z < 0.122) have CIC weight there, so the slab takes all of the probes' reaction and
  // the loose layer none. (Given to the probes' own cells, the loose layer took the most of it,
  // the slab 18 %; given to their CIC cells moved one on, 3/4 on layer 29 and 1/4 on layer 30,
  // the slab took 81 %.)
  HarrisCrightonStress stress;
  threads_test::ThreadsGuard guard;
  threads_test::set_threads(1);
  const double dt = 1e-3, e = 0.5;
  CylinderParticles P;
  std::uint32_t id = packed_slab(P);
  const std::size_t loose0 = P.size();
  RandomStream rng(7, 8, 0);
  while (P.size() < loose0 + 60)
    add_cylinder(P, Vec3(rng.uniform(0.2, 0.3), rng.uniform(0.2, 0.3), 0.123), Vec3::Zero(), id++);
  const std::size_t probe0 = P.size();
  for (const double x : {0.23, 0.25, 0.27})
    add_cylinder(P, Vec3(x, 0.25, 0.123), Vec3(0.1, 0, -1.0), id++);
  SolidsField f(gas_grid, {4, 4, 25});
  deposit_cylinders<10>(f, P, SolidsMoments::full, stress);
  const CylinderParticles before = P;
  PackingReaction reaction;
  const PackingStats st =
      apply_packing_correction<10>(P, 0, P.size(), f, stress, dt, e, 1e-3, nullptr, &reaction);
  const auto dp_z = [&](std::size_t n0, std::size_t n1) {
    double m = 0.0;
    for (std::size_t n = n0; n < n1; ++n) m += P.mass[n].m * (P.u_w[n].z() - before.u_w[n].z());
    return m;
  };
  // only the probes move into denser packing (the rest is at rest, or moves up relative to the
  // probes' mean)
  REQUIRE(st.corrected == 3);
  // the probes' loss: what the limiter took, less what came back to them through layer 30
  double J = 0.0; // the reaction handed out (minus the probes' corrections) [kg m/s]
  for (std::size_t n = probe0; n < P.size(); ++n) J -= P.mass[n].m * reaction.du[n].z();
  const double slab = dp_z(0, loose0), loose = dp_z(loose0, probe0),
               probes = dp_z(probe0, P.size());
  INFO("reaction " << J << " kg m/s: the slab " << slab << ", the loose layer " << loose
                   << ", the probes (their change and their share) " << probes);
  REQUIRE(J < 0.0); // downwards: the probes were stopped
  CHECK(slab + loose + probes == Approx(0.0).margin(1e-12 * std::fabs(J)));
  CHECK(slab == Approx(J).epsilon(1e-9));
  CHECK(loose == 0.0);
}

TEST_CASE("packing correction with the reaction: sideways, the reaction goes to the packing "
          "along x",
          "[solids_field]") {
  // a packed block at rest in 0.25 < x < 0.30 (fine columns 10 and 11, 25 mm wide), 0.2 < y <
  // 0.3, 0.10 < z < 0.12, and probes just left of it (x = 0.245, column 9, whose nearest cell is
  // column 9: its centre is 0.2375) moving +x into it, slowly down. The correction's largest
  // component is along x, so their reaction goes one column on, +x, to column 10: the block's
  // (with the axis taken as z it goes one layer down in column 9, where the probes hold more of
  // the volume: they got 13 % of it back, against 0.2 % along x). The x momentum is conserved
  CylinderParticles P;
  std::uint32_t id = add_at_rest(P, 500, Vec3(0.252, 0.2, 0.1), Vec3(0.3, 0.3, 0.12), 11, 0);
  const std::size_t probe0 = P.size();
  for (const double z : {0.104, 0.11, 0.116})
    add_cylinder(P, Vec3(0.245, 0.25, z), Vec3(1.0, 0, -0.1), id++);
  const CorrectedWithReaction r = correct_with_reaction(P);
  REQUIRE(r.st.corrected >= 3);
  // the shares: each cylinder's change less its own correction (reaction.du: no wall is near)
  Vec3 J = Vec3::Zero(), J_probes = Vec3::Zero(), to_probes = Vec3::Zero(), total = Vec3::Zero();
  for (std::size_t n = 0; n < P.size(); ++n) {
    const Vec3 dp = P.mass[n].m * (P.u_w[n] - r.before.u_w[n]);
    total += dp;
    J -= P.mass[n].m * r.reaction.du[n];
    if (n >= probe0) {
      J_probes -= P.mass[n].m * r.reaction.du[n];
      to_probes += dp - P.mass[n].m * r.reaction.du[n];
    }
  }
  INFO("corrected " << r.st.corrected << "; the reactions " << J.transpose() << ", the probes' "
                    << J_probes.transpose() << "; shared back to the probes "
                    << to_probes.transpose() << "; total change " << total.transpose()
                    << " kg m/s");
  REQUIRE(J_probes.x() > 0.0); // the probes were pushed back, −x
  for (std::size_t n = probe0; n < P.size(); ++n)
    CHECK(std::fabs(r.reaction.du[n].x()) > std::fabs(r.reaction.du[n].z()));
  CHECK(total.norm() <= 1e-12 * J.norm());
  // the block takes the probes' reaction: they get back less than 5 % of it (they reach 0.3 into
  // column 10; the block's own small corrections, relative to a mean the probes shift, hand some
  // back the other way)
  CHECK(std::fabs(to_probes.x()) < 0.05 * J_probes.x());
}

TEST_CASE("packing correction with the reaction: a target cell that holds nothing gives the "
          "reaction to the element's own cell",
          "[solids_field]") {
  // a thin dense layer: 150 cylinders at rest with 0.118 < z < 0.119, all above fine layer 29's
  // centre (0.118), so their CIC weights reach layers 29 and 30 only and layer 28 holds nothing.
  // A probe in it at z = 0.1195 falling: its nearest cell is in layer 29, the cell one on, down,
  // in layer 28, is empty, so the reaction goes to its own cell in layer 29: to the layer's
  // cylinders (and a little back to the probe). Nothing is lost (an R_c / V_c over an empty
  // cell would reach no cylinder)
  CylinderParticles P;
  std::uint32_t id = add_at_rest(P, 150, Vec3(0.2, 0.2, 0.118), Vec3(0.3, 0.3, 0.119), 13, 0);
  const std::size_t probe = P.size();
  add_cylinder(P, Vec3(0.25, 0.25, 0.1195), Vec3(0, 0, -1.0), id++);
  const CorrectedWithReaction r = correct_with_reaction(P);
  const std::size_t nxy = static_cast<std::size_t>(r.field.grid().nx() * r.field.grid().ny());
  for (std::size_t c = 28 * nxy; c < 29 * nxy; ++c) REQUIRE(r.field.bare_volume(c) == 0.0);
  REQUIRE(r.field.max_phi_s() > HarrisCrightonStress{}.params.phi_cp);
  REQUIRE(r.st.corrected == 1);
  Vec3 layer = Vec3::Zero(), total = Vec3::Zero();
  for (std::size_t n = 0; n < P.size(); ++n) {
    const Vec3 dp = P.mass[n].m * (P.u_w[n] - r.before.u_w[n]);
    total += dp;
    if (n != probe) layer += dp;
  }
  const double J = -P.mass[probe].m * r.reaction.du[probe].z();
  INFO("reaction " << J << ", the layer's change " << layer.transpose() << ", total "
                   << total.transpose() << " kg m/s");
  REQUIRE(J < 0.0);
  CHECK(total.norm() <= 1e-12 * std::fabs(J));
  CHECK(layer.z() < 0.5 * J); // most of it to the layer's cylinders
}

TEST_CASE("packing correction with the reaction: at the top, the outlet, nothing is lost",
          "[solids_field]") {
  // a packed slab in the top 10 mm of the riser (its top is the outlet, not a wall) and probes
  // rising into it: the corrections push them down, and their reaction, one fine cell on upwards,
  // lies beyond the top for the elements of the last layer: those give it to their own cells'
  // cylinders, so the total momentum is unchanged to round-off
  HarrisCrightonStress stress;
  threads_test::ThreadsGuard guard;
  threads_test::set_threads(1);
  const double dt = 1e-3, e = 0.5;
  CylinderParticles P;
  RandomStream rng(9, 10, 0);
  std::uint32_t id = 0;
  while (P.size() < 700)
    add_cylinder(P, Vec3(rng.uniform(0.2, 0.3), rng.uniform(0.2, 0.3), rng.uniform(2.99, 2.9995)),
                 Vec3::Zero(), id++);
  for (const double x : {0.23, 0.25, 0.27})
    add_cylinder(P, Vec3(x, 0.25, 2.9975), Vec3(0.1, 0, 1.0), id++);
  SolidsField f(gas_grid, {4, 4, 25});
  deposit_cylinders<10>(f, P, SolidsMoments::full, stress);
  const CylinderParticles before = P;
  PackingReaction reaction;
  const PackingStats st =
      apply_packing_correction<10>(P, 0, P.size(), f, stress, dt, e, 1e-3, nullptr, &reaction);
  REQUIRE(st.corrected > 0);
  Vec3 dm = Vec3::Zero(), shared = Vec3::Zero();
  for (std::size_t n = 0; n < P.size(); ++n) {
    dm += P.mass[n].m * (P.u_w[n] - before.u_w[n]);
    shared += P.mass[n].m * reaction.du[n];
  }
  INFO("corrected " << st.corrected << ", their change " << shared.transpose() << ", total change "
                    << dm.transpose() << " kg m/s");
  REQUIRE(shared.norm() > 0.0);
  CHECK(dm.norm() <= 1e-12 * shared.norm());
}

TEST_CASE("packing correction with the reaction: a wall takes the reaction of a cylinder that "
          "touches it",
          "[solids_field]") {
  // a packed slab against the side wall x = 0 (0.002 < x < 0.03; the fine cells are 25 mm
  // across) and a probe in it at x = 0.02 moving towards the wall, into denser packing: the
  // correction pushes the probe away from the wall (+x). It lies within a fine cell of the wall,
  // so the wall takes the x reaction: the total x momentum grows by exactly the probe's change
  // (the slab at rest is not corrected, so nothing else is shared)
  HarrisCrightonStress stress;
  threads_test::ThreadsGuard guard;
  threads_test::set_threads(1);
  const double dt = 1e-3, e = 0.5;
  CylinderParticles P;
  RandomStream rng(5, 6, 0);
  std::uint32_t id = 0;
  while (P.size() < 700) // axes along y (add_cylinder's orientation): half-extent d/2 in x
    add_cylinder(P, Vec3(rng.uniform(0.002, 0.03), rng.uniform(0.2, 0.3), rng.uniform(1.0, 1.1)),
                 Vec3::Zero(), id++);
  const std::size_t probe = P.size();
  add_cylinder(P, Vec3(0.02, 0.25, 1.05), Vec3(-1.0, 0, 0), id++);
  SolidsField f(gas_grid, {4, 4, 25});
  deposit_cylinders<10>(f, P, SolidsMoments::full, stress);
  const CylinderParticles before = P;
  PackingReaction reaction;
  apply_packing_correction<10>(P, 0, P.size(), f, stress, dt, e, 1e-3, nullptr, &reaction);
  REQUIRE(touches_wall(P.x_w[probe], P.axis(probe), P.d[probe], P.L[probe], 0, -1, 0.5,
                       f.grid().spacing().x()));
  Vec3 dm = Vec3::Zero();
  for (std::size_t n = 0; n < P.size(); ++n) dm += P.mass[n].m * (P.u_w[n] - before.u_w[n]);
  const double dp_probe = P.mass[probe].m * (P.u_w[probe].x() - before.u_w[probe].x());
  INFO("probe " << before.u_w[probe].transpose() << " -> " << P.u_w[probe].transpose()
                << "; total momentum change " << dm.transpose() << " kg m/s");
  REQUIRE(dp_probe > 0.0); // pushed away from the wall
  CHECK(dm.x() == Approx(dp_probe).epsilon(1e-9));
  CHECK(std::fabs(dm.y()) + std::fabs(dm.z()) <= 1e-12 * dp_probe);
}

TEST_CASE("packing correction: with a cut-off stress, a loose region is skipped, a packed one "
          "is not",
          "[solids_field]") {
  // the packed slab of the case above with a probe falling into it, and far above it two loose
  // cylinders 10 mm apart in height (their cells do not overlap: each sees only its own deposit,
  // φs well below the cut-off, which without the cut-off still pushes it slightly)
  const double dt = 1e-3, e = 0.5;
  const auto build = [](CylinderParticles& P) {
    std::uint32_t id = packed_slab(P);
    add_cylinder(P, Vec3(0.25, 0.25, 0.123), Vec3(0, 0, -1.0), id++); // the probe
    add_cylinder(P, Vec3(0.25, 0.25, 1.00), Vec3(0, 0, 0.5), id++);   // two loose cylinders
    add_cylinder(P, Vec3(0.25, 0.25, 1.01), Vec3(0, 0, -0.5), id++);
  };
  const std::size_t probe = 700, loose = 701;
  for (const bool with_cut : {false, true}) {
    HarrisCrightonStress stress;
    if (with_cut) stress.params.phi_cut = 0.4 * stress.params.phi_cp;
    CylinderParticles P;
    build(P);
    SolidsField f(gas_grid, {4, 4, 25});
    deposit_cylinders<10>(f, P, SolidsMoments::full, stress);
    REQUIRE(f.phi_s(P.x_w[loose]) < 0.4 * stress.params.phi_cp);
    REQUIRE(f.phi_s(P.x_w[loose + 1]) < 0.4 * stress.params.phi_cp);
    const CylinderParticles before = P;
    const PackingStats st = apply_packing_correction<10>(P, probe, probe + 3, f, stress, dt, e);
    // the probe entering the packing is stopped either way
    CHECK(P.u_w[probe].z() > before.u_w[probe].z());
    int loose_changed = 0;
    for (std::size_t n = loose; n < loose + 2; ++n) {
      loose_changed += P.u_w[n] != before.u_w[n];
      if (with_cut) { // no stress on their cells: bit for bit untouched, and not counted
        CHECK(P.u_w[n] == before.u_w[n]);
        CHECK(P.x_w[n] == before.x_w[n]);
        CHECK(P.omega_b[n] == before.omega_b[n]);
      }
    }
    if (with_cut) {
      CHECK(st.corrected == 1u); // the probe alone
    } else {                     // the full stress acts on the pair too, if only slightly
      CHECK(loose_changed >= 1);
      CHECK(st.corrected == 1u + static_cast<unsigned>(loose_changed));
    }
  }
}

namespace {
/// The trilinear interpolant at x of cell values q(i, j, k) on the cell centres of g, and its
/// gradient, written out here from the definition (not from SolidsField or deposition.hpp):
/// along an axis within half a cell of a wall, the wall cell's value and no gradient.
struct Trilinear {
  double value = 0.0;
  Vec3 grad = Vec3::Zero();
};
template <class Q> Trilinear trilinear(const StructuredGrid& g, const Vec3& x, Q q) {
  const int n[3] = {g.nx(), g.ny(), g.nz()};
  int lo[3], hi[3];
  double f[3];
  bool steps[3];
  for (int a = 0; a < 3; ++a) {
    const double s = x[a] / g.spacing()[a] - 0.5;
    steps[a] = s > 0.0 && s < n[a] - 1;
    lo[a] = steps[a] ? static_cast<int>(std::floor(s)) : (s <= 0.0 ? 0 : n[a] - 1);
    hi[a] = steps[a] ? lo[a] + 1 : lo[a];
    f[a] = steps[a] ? s - std::floor(s) : 0.0;
  }
  Trilinear t;
  for (int c = 0; c < 2; ++c)
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a) {
        const int ijk[3] = {a ? hi[0] : lo[0], b ? hi[1] : lo[1], c ? hi[2] : lo[2]};
        const double v = q(g.index(ijk[0], ijk[1], ijk[2]));
        const double w[3] = {a ? f[0] : 1 - f[0], b ? f[1] : 1 - f[1], c ? f[2] : 1 - f[2]};
        const double dw[3] = {a ? 1.0 : -1.0, b ? 1.0 : -1.0, c ? 1.0 : -1.0}; // d w / d f
        t.value += w[0] * w[1] * w[2] * v;
        t.grad[0] += steps[0] ? dw[0] * w[1] * w[2] * v / g.spacing()[0] : 0.0;
        t.grad[1] += steps[1] ? w[0] * dw[1] * w[2] * v / g.spacing()[1] : 0.0;
        t.grad[2] += steps[2] ? w[0] * w[1] * dw[2] * v / g.spacing()[2] : 0.0;
      }
  return t;
}
} // namespace

TEST_CASE("solids field: the packing correction's sample is the trilinear interpolant of the "
          "cells",
          "[solids_field]") {
  // packing_sample(cw) returns φs, ΔV_f ∇φs, ∇τ, Σ w V u and Σ w V; against the interpolant of
  // the cells' V and τ written out in this file, at points inside, near the side walls and the
  // floor (an axis that does not step); ū of a field of one velocity is that velocity
  SolidsField f(gas_grid, {4, 4, 25});
  RandomStream rng(5, 3, 0);
  const Vec3 v(0.4, -0.7, 1.3);
  for (int e = 0; e < 600; ++e) {
    const Vec3 x(rng.uniform(0.0, 0.2), rng.uniform(0.0, 0.3), rng.uniform(0.0, 0.05));
    f.deposit(x, 2e-7, v);
  }
  const double phi_max = f.finish(HarrisCrightonStress{});
  REQUIRE(phi_max > 0.1);
  const StructuredGrid& g = f.grid();
  const double dV = g.cell_volume();
  const auto V = [&](std::size_t c) { return f.cell_volume_of_solid(c); };
  const auto tau = [&](std::size_t c) { return f.tau(c); };
  int walls = 0, stressed = 0;
  for (int t = 0; t < 300; ++t) {
    const Vec3 x(rng.uniform(0.0, 0.21), rng.uniform(0.0, 0.31), rng.uniform(0.0, 0.055));
    const CompactCellWeights cw = compact_cic_weights(g, x);
    walls += cw.steps != 7u;
    const PackingSample p = f.packing_sample(cw);
    const Trilinear rV = trilinear(g, x, V), rT = trilinear(g, x, tau);
    stressed += rT.grad.norm() > 0.0;
    CHECK(p.phi_s == Approx(rV.value / dV).epsilon(1e-12).margin(1e-15));
    CHECK(p.weight_volume == Approx(rV.value).epsilon(1e-12).margin(1e-22));
    for (int a = 0; a < 3; ++a) {
      CHECK(p.grad_V[a] == Approx(rV.grad[a]).epsilon(1e-10).margin(1e-14));
      CHECK(p.grad_tau[a] == Approx(rT.grad[a]).epsilon(1e-10).margin(1e-10));
      CHECK(p.Vu[a] == Approx(v[a] * rV.value).epsilon(1e-10).margin(1e-22));
    }
    // sample() is the same interpolant, divided out
    const SolidsSample s = f.sample(x);
    CHECK(s.phi_s == p.phi_s);
    if (s.weight_volume > 0.0) CHECK((s.u_mean - v).norm() < 1e-12);
  }
  CHECK(walls > 10);     // some points within half a fine cell of a wall or the floor
  CHECK(stressed > 100); // and most where the stress has a gradient
}

namespace {
/// Total, mean and variance along axis a of the fine cells' solid volume (cell centres).
struct Spread {
  double total = 0.0;
  Vec3 mean = Vec3::Zero(), var = Vec3::Zero();
};
Spread spread_of(const SolidsField& f) {
  Spread s;
  const StructuredGrid& g = f.grid();
  Vec3 m1 = Vec3::Zero(), m2 = Vec3::Zero();
  for (std::size_t c = 0; c < g.cells(); ++c) {
    const double V = f.cell_volume_of_solid(c);
    if (V == 0.0) continue;
    const Vec3 x = g.centre(g.cell(c));
    s.total += V;
    m1 += V * x;
    m2 += V * x.cwiseProduct(x);
  }
  s.mean = m1 / s.total;
  s.var = m2 / s.total - s.mean.cwiseProduct(s.mean);
  return s;
}
} // namespace

TEST_CASE("solids field: the kernel gives a deposit the variance sigma^2 on any finer grid",
          "[solids_field]") {
  // One element: CIC alone spreads it with variance f(1 - f) h^2 per axis (f its fraction past
  // the cell centre before it); the kernel's diffusion adds sigma^2 - h^2/6 (the heat kernel's
  // 2T: each explicit step's stencil adds exactly 2 lambda h^2 away from the walls), and conserves
  // the volume and the velocity (u_mean = v wherever it reached).
  const std::array<double, 3> sigma{0.02, 0.015, 0.008};
  const HarrisCrightonStress stress{};
  for (const std::array<int, 3>& r : {std::array<int, 3>{4, 4, 25}, std::array<int, 3>{8, 8, 50}}) {
    SolidsField f(gas_grid, r);
    f.set_kernel(sigma);
    const Vec3 h = f.grid().spacing();
    for (int a = 0; a < 3; ++a)
      CHECK(f.kernel_steps()[static_cast<std::size_t>(a)] ==
            static_cast<int>(
                std::ceil((sigma[static_cast<std::size_t>(a)] * sigma[static_cast<std::size_t>(a)] -
                           h[a] * h[a] / 6.0) /
                          (h[a] * h[a]))));
    CHECK(f.kernel_steps()[2] >= 2); // z diffuses in several steps
    for (const Vec3& frac : {Vec3(0.0, 0.0, 0.0), Vec3(0.3, 0.7, 0.45)}) {
      // an interior cell's centre, shifted by frac of a cell
      const Vec3 x =
          f.grid().centre(f.grid().nx() / 2, f.grid().ny() / 3, 100) + frac.cwiseProduct(h);
      f.records().assign(1, SolidsRecord{compact_cic_weights(f.grid(), x), 2e-6, Vec3(1, -2, 3)});
      f.deposit_records(1, SolidsMoments::full, stress);
      const Spread s = spread_of(f);
      CHECK(s.total == Approx(2e-6).epsilon(1e-13));
      for (int a = 0; a < 3; ++a) {
        const double sa = sigma[static_cast<std::size_t>(a)];
        const double cic = frac[a] * (1.0 - frac[a]) * h[a] * h[a];
        INFO("axis " << a << ", refinement " << r[0] << "," << r[1] << "," << r[2]);
        CHECK(s.mean[a] == Approx(x[a]).epsilon(1e-12));
        CHECK(s.var[a] == Approx(cic + sa * sa - h[a] * h[a] / 6.0).epsilon(1e-9));
      }
      CHECK(f.touched() > 8);
      // the velocity moments were diffused with the volume: ū = v at every reached point
      const SolidsSample p = f.sample(x + Vec3(0.3 * h.x(), -0.2 * h.y(), 1.6 * h.z()));
      CHECK(p.weight_volume > 0.0);
      CHECK((p.u_mean - Vec3(1, -2, 3)).norm() < 1e-12);
    }
  }
  // the CIC's own width, h/sqrt(6), or a narrower one: no diffusion, the bare CIC
  SolidsField f(gas_grid, {4, 4, 25});
  f.set_kernel({0.025 / std::sqrt(6.0), 0.001, 0.004 / std::sqrt(6.0)});
  CHECK(f.kernel_steps() == std::array<int, 3>{0, 0, 0});
  CHECK_FALSE(f.smoothing());
  CHECK_THROWS_AS(f.set_kernel({-0.01, 0.0, 0.0}), InputError);
}

TEST_CASE("solids field: the kernel's diffusion of a bed is conservative and the same on any "
          "thread count",
          "[solids_field]") {
  threads_test::ThreadsGuard guard;
  const population_support::Population pop = squeezed_bed();
  constexpr int N = 10;
  const HarrisCrightonStress stress{};
  double V_total = 0.0;
  for (std::size_t n = 0; n < pop.P.size(); ++n)
    V_total += 0.25 * pi * pop.P.d[n] * pop.P.d[n] * pop.P.L[n];
  std::vector<double> V_ref, tau_ref;
  double phi_ref = 0.0;
  for (int threads : {1, 2, 3}) {
    threads_test::set_threads(threads);
    SolidsField f(gas_grid, {8, 8, 50});
    f.set_kernel({0.02, 0.015, 0.008}); // 3, 2 and 15 steps on 6.25 x 6.25 x 2 mm cells
    REQUIRE(f.kernel_steps()[2] > 1);
    // twice: the second deposit starts from the first's cleared lists, the reached cells too
    for (int pass = 0; pass < 2; ++pass) {
      const double phi_max = deposit_cylinders<N>(f, pop.P, SolidsMoments::full, stress);
      std::vector<double> V(f.grid().cells()), tau(f.grid().cells());
      double sum = 0.0;
      for (std::size_t c = 0; c < V.size(); ++c) {
        V[c] = f.cell_volume_of_solid(c);
        tau[c] = f.tau(c);
        sum += V[c];
        if (V[c] < 0.0) FAIL("negative volume in cell " << c);
      }
      CHECK(sum == Approx(V_total).epsilon(1e-12));
      std::vector<double> V_s;
      f.restrict_volume(V_s);
      double coarse = 0.0;
      for (double v : V_s) coarse += v;
      CHECK(coarse == Approx(V_total).epsilon(1e-12));
      if (V_ref.empty()) {
        V_ref = V, tau_ref = tau, phi_ref = phi_max;
      } else {
        CHECK(phi_max == phi_ref);
        CHECK(V == V_ref);
        CHECK(tau == tau_ref);
      }
    }
    // the volume alone after a full deposit: the same volumes, the stress cleared
    deposit_cylinders<N>(f, pop.P, SolidsMoments::volume, stress);
    std::size_t differ = 0;
    for (std::size_t c = 0; c < V_ref.size(); ++c)
      differ += f.cell_volume_of_solid(c) != V_ref[c] || f.tau(c) != 0.0;
    CHECK(differ == 0);
    RandomStream rng(5, 0, 0);
    for (int m = 0; m < 2000; ++m)
      differ += f.sample(Vec3(rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.2)))
                    .u_mean != Vec3::Zero();
    CHECK(differ == 0);
  }
  SolidsField f(gas_grid, {4, 4, 25});
  CHECK_THROWS_AS(f.set_kernel({0.01, 0.01, 0.033}), InputError); // σ_z > 8 h_z
  CHECK_THROWS_AS(f.set_kernel({0.01, 0.01, std::nan("")}), InputError);
  CHECK(f.kernel_steps() == std::array<int, 3>{0, 0, 0}); // nothing taken from a refused σ
}

TEST_CASE("solids field: deposits far apart in height diffuse as separate runs of layers",
          "[solids_field]") {
  // two elements 0.6 m apart on 2 mm layers (16 z steps: each run 33 layers around its deposit,
  // the layers between never visited), one at the floor and one at the top (their runs meet the
  // walls): each keeps its volume, the inner two their mean and variance sigma^2 (the walls'
  // reflect, so narrower); every reached cell is listed, has its tau, and the next deposit
  // clears it; the same on 1, 2 and 3 threads, and on a team larger than the field was built for
  threads_test::ThreadsGuard guard;
  const std::array<double, 3> sigma{0.02, 0.015, 0.008};
  const HarrisCrightonStress stress{};
  std::vector<double> V_ref, tau_ref;
  for (const int threads : {1, 2, 3, -2}) { // −2: built on 1 thread, run on 2
    threads_test::set_threads(threads < 0 ? 1 : threads);
    SolidsField f(gas_grid, {8, 8, 50});
    if (threads < 0) threads_test::set_threads(-threads);
    f.set_kernel(sigma);
    REQUIRE(f.kernel_steps()[2] == 16);
    const StructuredGrid& g = f.grid();
    const int top = g.nz() - 1;
    const Vec3 a = g.centre(g.nx() / 2, g.ny() / 2, 100), b = g.centre(g.nx() / 3, g.ny() / 2, 400);
    const Vec3 floor = g.centre(g.nx() / 2, g.ny() / 2, 0), roof = g.centre(3, 5, top);
    const double Vs[4] = {1e-6, 3e-6, 2e-6, 4e-6};
    const int centre[4] = {100, 400, 0, top};
    f.records() = {SolidsRecord{compact_cic_weights(g, a), Vs[0], Vec3(0, 0, 1)},
                   SolidsRecord{compact_cic_weights(g, b), Vs[1], Vec3(0, 0, 1)},
                   SolidsRecord{compact_cic_weights(g, floor), Vs[2], Vec3(0, 0, 1)},
                   SolidsRecord{compact_cic_weights(g, roof), Vs[3], Vec3(0, 0, 1)}};
    const double phi_max = f.deposit_records(4, SolidsMoments::full, stress);
    double V[4] = {0, 0, 0, 0}, m1[4] = {0, 0, 0, 0}, m2[4] = {0, 0, 0, 0};
    std::size_t outside = 0, nonzero = 0, wrong_tau = 0;
    double largest = 0.0;
    std::vector<double> Vc(g.cells()), tc(g.cells());
    for (std::size_t c = 0; c < g.cells(); ++c) {
      const double v = f.cell_volume_of_solid(c);
      Vc[c] = v, tc[c] = f.tau(c);
      if (v == 0.0) {
        wrong_tau += tc[c] != 0.0;
        continue;
      }
      ++nonzero;
      largest = std::max(largest, v / g.cell_volume());
      wrong_tau += tc[c] != stress.tau(v / g.cell_volume());
      const int k = g.cell(c).k;
      const int which = k < 50 ? 2 : (k < 250 ? 0 : (k < 1000 ? 1 : 3));
      outside += std::abs(k - centre[which]) > 17; // the 16 steps' reach (and the CIC's cell)
      const double z = g.centre(g.cell(c)).z();
      V[which] += v;
      m1[which] += v * z;
      m2[which] += v * z * z;
    }
    INFO("threads " << threads);
    CHECK(outside == 0);
    CHECK(wrong_tau == 0);
    CHECK(f.touched() >= nonzero);
    CHECK(phi_max == largest);
    for (int w = 0; w < 4; ++w) CHECK(V[w] == Approx(Vs[w]).epsilon(1e-13));
    std::vector<double> V_s;
    f.restrict_volume(V_s);
    double coarse = 0.0;
    for (double v : V_s) coarse += v;
    CHECK(coarse == Approx(1e-5).epsilon(1e-13));
    const double h = g.spacing().z(), expect = sigma[2] * sigma[2] - h * h / 6.0;
    for (int w = 0; w < 2; ++w) {
      const double mean = m1[w] / V[w], var = m2[w] / V[w] - mean * mean;
      CHECK(mean == Approx(w == 0 ? a.z() : b.z()).epsilon(1e-12));
      CHECK(var == Approx(expect).epsilon(1e-9));
    }
    // at the walls: no volume beyond them, a reflected (narrower) spread inside
    for (int w = 2; w < 4; ++w) {
      const double mean = m1[w] / V[w];
      CHECK((w == 2 ? mean > floor.z() : mean < roof.z()));
      CHECK(m2[w] / V[w] - mean * mean < expect);
    }
    if (V_ref.empty()) {
      V_ref = Vc, tau_ref = tc;
    } else {
      CHECK(Vc == V_ref);
      CHECK(tc == tau_ref);
    }
    // the next deposit (one element elsewhere) clears every cell the runs reached
    f.records() = {SolidsRecord{compact_cic_weights(g, g.centre(4, 4, 700)), 1e-6, Vec3::Zero()}};
    f.deposit_records(1, SolidsMoments::full, stress);
    std::size_t stale = 0;
    for (std::size_t c = 0; c < g.cells(); ++c)
      if (std::abs(g.cell(c).k - 700) > 17)
        stale += f.cell_volume_of_solid(c) != 0.0 || f.tau(c) != 0.0;
    CHECK(stale == 0);
  }
}
