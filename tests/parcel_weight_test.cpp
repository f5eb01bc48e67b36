// Parcels (issue 16, part 1): RiserConfig::parcel_weight W, each simulated cylinder standing for
// W real ones (the MP-PIC parcel of Andrews & O'Rourke 1996, Int. J. Multiphase Flow 22:379;
// Snider 2001). W multiplies what the cylinders give the cells (the volume of Eq. 1, the solids
// field of the particle-scale voidage and the particle stress, the momentum exchange of Eq. 2 and
// the coefficients of Eqs. 17–18) and the number density of the pairing, n = W N/ΔV (Eq. 27,
// NanbuCollider::Params::W); a parcel moves as one real cylinder.
//
// References, not the code's own output:
// - exact: W = 2 over N cylinders deposits what W = 1 deposits over the same N cylinders taken
//   twice (each cylinder and its copy), to round-off — the definition of a parcel;
// - statistical, the test: W = 2 with N/2 parcels gives the pressure drop of W = 1 with
//   N cylinders (Ergun's fixed bed at 1 m/s, the bed's weight at 2 m/s), and the same collision
//   rate per real cylinder, ν = n σ g (kinetic theory: a property of the real number density).
// Release, the statistical case tagged [slow] (four riser runs of 1.2–2 s).
#include <matchstick/coupling/riser.hpp>

#include <catch2/catch.hpp>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>

using namespace matchstick;
using namespace matchstick::coupling;

namespace {

RiserConfig bed_case(long N, double W, double U, double end_time) {
  RiserConfig c;
  c.particles = N;
  c.parcel_weight = W;
  c.inlet_velocity = U;
  c.end_time = end_time;
  c.write_every = 0;
  c.quiet = true;
#if defined(_OPENMP)
  c.threads = std::max(1, omp_get_max_threads());
#endif
  return c;
}

/// Copies cylinder `from` of Q into slot `to` of P (state, size, mass, identity).
void copy_cylinder(CylinderParticles& P, std::size_t to, const CylinderParticles& Q,
                   std::size_t from) {
  P.x_w[to] = Q.x_w[from];
  P.u_w[to] = Q.u_w[from];
  P.q_wb[to] = Q.q_wb[from];
  P.omega_b[to] = Q.omega_b[from];
  P.d[to] = Q.d[from];
  P.L[to] = Q.L[from];
  P.mass[to] = Q.mass[from];
  P.id[to] = Q.id[from];
}

double max_abs(const Vec3& v) { return v.cwiseAbs().maxCoeff(); }

struct BedRun {
  double pressure_drop = 0.0;       ///< averaged over the window [Pa]
  double collisions_per_real = 0.0; ///< collisions per real cylinder per second [1/s]
  double holdup = 0.0;
  double bed_height = 0.0; ///< 90th percentile of the centroid heights, averaged likewise [m]
  double real_cylinders = 0.0;
};

BedRun run(const RiserConfig& c, double average_over) {
  Riser<SoundModel> r(c);
  r.initialise();
  const auto steps = r.steps_for(c.end_time), avg_from = r.steps_for(c.end_time - average_over);
  BedRun out;
  int samples = 0;
  std::uint64_t coll0 = 0;
  for (std::int64_t s = 0; s < steps; ++s) {
    if (s == avg_from) coll0 = r.counters().particle_collisions;
    r.step();
    if (s >= avg_from && s % 10 == 0) {
      out.pressure_drop += r.gas_solver()->pressure_drop();
      out.bed_height += bed_state(r.particles(), r.grid(), c.riser[2]).height_m;
      ++samples;
    }
  }
  out.pressure_drop /= samples;
  out.bed_height /= samples;
  // a collision changes two cylinders' velocities (the pair), each a parcel of W real ones: per
  // real cylinder, W × 2 × (pair collisions)/(W N) = 2 × collisions / N per unit time
  out.collisions_per_real = 2.0 * static_cast<double>(r.counters().particle_collisions - coll0) /
                            (static_cast<double>(r.particles().size()) * average_over);
  out.holdup = r.solids_holdup();
  out.real_cylinders = r.real_cylinders();
  return out;
}

} // namespace

TEST_CASE("parcels: W = 2 deposits what each cylinder and a copy of it deposit at W = 1",
          "[parcel]") {
  constexpr long N = 400;
  const RiserConfig pc = bed_case(N, 2.0, 2.0, 1.0);
  RiserConfig tc = bed_case(2 * N, 1.0, 2.0, 1.0);
  tc.solids_kernel = pc.deposit_kernel(); // the parcel's kernel, W^⅓ wider than one cylinder's
  Riser<SoundModel> parcels(pc);
  Riser<SoundModel> twice(tc);
  parcels.initialise();
  twice.initialise();
  {
    CylinderParticles& P = twice.particles();
    const CylinderParticles& Q = parcels.particles();
    for (std::size_t n = 0; n < P.size(); ++n) copy_cylinder(P, n, Q, n / 2);
  }
  // the inventory: the same real cylinders, solid volume, hold-up and packed height
  CHECK(parcels.real_cylinders() == 2.0 * N);
  CHECK(parcels.solid_volume() == Approx(twice.solid_volume()).epsilon(1e-13));
  CHECK(parcels.packed_bed_height() == Approx(twice.packed_bed_height()).epsilon(1e-13));

  // one particle step: the solids field at its start and the step's exchange (records made
  // before the collisions, so the pairing's different random draws do not enter)
  parcels.step();
  twice.step();
  const SolidsField& fp = parcels.solids();
  const SolidsField& ft = twice.solids();
  REQUIRE(fp.grid().cells() == ft.grid().cells());
  double V_max = 0.0, V_diff = 0.0;
  for (std::size_t c = 0; c < fp.grid().cells(); ++c) {
    V_max = std::max(V_max, ft.cell_volume_of_solid(c));
    V_diff = std::max(V_diff, std::fabs(fp.cell_volume_of_solid(c) - ft.cell_volume_of_solid(c)));
  }
  INFO("largest fine-cell solid volume " << V_max << " m³, largest difference " << V_diff);
  CHECK(V_max > 0.0);
  CHECK(V_diff <= 1e-12 * V_max);
  CHECK(fp.max_phi_s() == Approx(ft.max_phi_s()).epsilon(1e-12));

  const CouplingAccumulator& ap = parcels.accumulator();
  const CouplingAccumulator& at = twice.accumulator();
  double I_max = 0.0, I_diff = 0.0, K_max = 0.0, K_diff = 0.0, Kv_max = 0.0, Kv_diff = 0.0;
  for (std::size_t c = 0; c < ap.impulse_w.size(); ++c) {
    I_max = std::max(I_max, max_abs(at.impulse_w[c]));
    I_diff = std::max(I_diff, max_abs(ap.impulse_w[c] - at.impulse_w[c]));
    K_max = std::max(K_max, at.K_dt[c]);
    K_diff = std::max(K_diff, std::fabs(ap.K_dt[c] - at.K_dt[c]));
    Kv_max = std::max(Kv_max, max_abs(at.Kv_dt[c]));
    Kv_diff = std::max(Kv_diff, max_abs(ap.Kv_dt[c] - at.Kv_dt[c]));
  }
  CHECK(Kv_max > 0.0);
  CHECK(Kv_diff <= 1e-12 * Kv_max);
  INFO("impulse: largest " << I_max << " N s, difference " << I_diff << "; K Δt: largest " << K_max
                           << " kg, difference " << K_diff);
  CHECK(I_max > 0.0);
  CHECK(I_diff <= 1e-12 * I_max);
  CHECK(K_max > 0.0);
  CHECK(K_diff <= 1e-12 * K_max);
  CHECK(ap.time == at.time);
  // (the pairing draws differently at W = 2; it is compared statistically below)
}

TEST_CASE("parcels: a riser of W = 2 restored from its checkpoint mid gas step continues bit for "
          "bit, and refuses a checkpoint of another W",
          "[parcel]") {
  RiserConfig c = bed_case(300, 2.0, 5.0, 1.0);
  Riser<SoundModel> a(c);
  a.initialise();
  for (int s = 0; s < 17; ++s) a.step(); // mid gas step: the exchange accumulated holds W
  const std::string bytes = a.checkpoint_bytes();
  Riser<SoundModel> b(c);
  b.restore(bytes);
  for (int s = 0; s < 23; ++s) {
    a.step();
    b.step();
  }
  CHECK(b.state_hash() == a.state_hash());
  c.parcel_weight = 3.0;
  Riser<SoundModel> other(c);
  CHECK_THROWS_WITH(other.restore(bytes), Catch::Contains("parcel-weight=2"));
}

TEST_CASE("parcels: the gas-grid volume (Eq. 1, the paper's path) and the packing correction of "
          "a parcel are those of its W cylinders",
          "[parcel]") {
  // a packed layer: 400 cylinders in 0.1 × 0.1 × 0.04 m (φs ≈ 0.4, above the stress's cut-off)
  const StructuredGrid gas(1, 1, 6, 0.1, 0.1, 0.6);
  FeedParams f;
  f.Lx = f.Ly = 0.1;
  f.h_feed = 0.04;
  CylinderParticles Q, P; // Q: 200 parcels of W = 2; P: each of them twice at W = 1
  for (std::uint32_t n = 0; n < 200; ++n) feed_new(Q, f, 7, n, n);
  for (std::size_t n = 0; n < 400; ++n) {
    P.add(Vec3::Zero(), Vec3::Zero(), Quat::Identity(), Vec3::Zero(), f.d, f.L, f.rho_s, 0);
    copy_cylinder(P, n, Q, n / 2);
  }
  for (std::size_t n = 0; n < Q.size(); ++n) { // moving, so the correction has work to do
    Q.u_w[n] = Vec3(0.1 * std::sin(0.7 * static_cast<double>(n)), 0.0, -0.3);
    P.u_w[2 * n] = P.u_w[2 * n + 1] = Q.u_w[n];
  }

  // Eq. (1) on the gas grid (the paper's model: no solids field)
  CouplingAccumulator aq, ap;
  aq.resize(gas.cells());
  ap.resize(gas.cells());
  deposit_volume(aq, gas, Q, all_particles(Q), 2.0);
  deposit_volume(ap, gas, P, all_particles(P));
  double V = 0.0;
  for (std::size_t c = 0; c < gas.cells(); ++c) {
    CHECK(aq.V_s[c] == Approx(ap.V_s[c]).epsilon(1e-13).margin(1e-18));
    V += aq.V_s[c];
  }
  CHECK(V == Approx(400.0 * 0.25 * pi * f.d * f.d * f.L).epsilon(1e-12)); // the real volume

  // the fine field and the particle stress: the parcel's velocity change is each copy's
  HarrisCrightonStress stress;
  stress.params.phi_cut = 0.4 * stress.params.phi_cp;
  RiserConfig cfg;
  cfg.parcel_weight = 2.0;
  SolidsField fq(gas, {4, 4, 25}), fp(gas, {4, 4, 25});
  fq.set_kernel(cfg.deposit_kernel());
  fp.set_kernel(cfg.deposit_kernel());
  deposit_cylinders<n_elements>(fq, Q, SolidsMoments::full, stress, 2.0);
  deposit_cylinders<n_elements>(fp, P, SolidsMoments::full, stress);
  CHECK(fq.max_phi_s() > stress.params.phi_cut); // the stress acts
  CHECK(fq.max_phi_s() == Approx(fp.max_phi_s()).epsilon(1e-12));
  const CylinderParticles Q0 = Q;
  const PackingStats sq =
      apply_packing_correction<n_elements>(Q, 0, Q.size(), fq, stress, 1e-3, 0.5);
  const PackingStats sp =
      apply_packing_correction<n_elements>(P, 0, P.size(), fp, stress, 1e-3, 0.5);
  CHECK(sq.corrected > 20); // a tenth of the parcels or more
  CHECK(sp.corrected == 2 * sq.corrected);
  double du_max = 0.0, diff = 0.0;
  for (std::size_t n = 0; n < Q.size(); ++n) {
    du_max = std::max(du_max, max_abs(Q.u_w[n] - Q0.u_w[n]));
    for (std::size_t k : {2 * n, 2 * n + 1}) {
      diff = std::max(diff, max_abs(P.u_w[k] - Q.u_w[n]));
      diff = std::max(diff, max_abs(P.omega_b[k] - Q.omega_b[n]));
    }
  }
  INFO("largest velocity change " << du_max << " m/s, largest parcel-copy difference " << diff);
  CHECK(du_max > 1e-3);
  CHECK(diff <= 1e-12 * du_max);
}

TEST_CASE("parcels: a lone parcel's own solid fraction, with the kernel widened W^1/3, is that of "
          "a Gaussian estimate, not W times a cylinder's",
          "[parcel]") {
  // What the drag's voidage and the stress read back at a lone cylinder's elements is its own
  // deposit: the deposit kernel D (variance σ_D² per axis: the CIC's h²/6, widened by diffusion),
  // read through the adjoint CIC R (h²/6), between elements whose offsets along the axis p have
  // the variance s² = Σ V_i a_i²/V, so pair differences 2 s² p_a². As Gaussians, the mean read
  // back is W V_p / Π_a √(2π (σ_D,a² + σ_R,a² + 2 s² p_a²)): a parcel of W with the kernel widened
  // W^⅓ (σ_D² × W^⅔ from the same h²/6) reads, relative to one cylinder,
  //   ratio = W Π_a √((σ_D1,a² + σ_R,a² + 2 s² p_a²)/(W^⅔ σ_D1,a² + σ_R,a² + 2 s² p_a²)),
  // between 1 (a point parcel on a fine grid) and W (no widening). The hats are not Gaussians,
  // so within 20 %.
  const StructuredGrid gas(5, 5, 30, 0.5, 0.5, 3.0);
  FeedParams f;
  const Quat q(Eigen::AngleAxisd(0.9, Vec3(1, 1, 0).normalized()));
  const Vec3 p = q * Vec3::UnitZ();
  CylinderParticles one;
  one.add(Vec3(0.2513, 0.2377, 1.5021), Vec3::Zero(), q, Vec3::Zero(), f.d, f.L, f.rho_s, 0);
  const auto read_back = [&](double W, bool widen) {
    RiserConfig cfg;
    cfg.parcel_weight = W;
    SolidsField field(gas, {4, 4, 25});
    field.set_kernel(widen ? cfg.deposit_kernel() : cfg.solids_kernel);
    deposit_cylinders<n_elements>(field, one, SolidsMoments::volume, NoParticleStress{}, W);
    double phi = 0.0;
    for (int i = 0; i < n_elements; ++i)
      phi += field.phi_s(field.records()[static_cast<std::size_t>(i)].cw) / n_elements;
    return phi;
  };
  constexpr double W = 8.0;
  const double real = read_back(1.0, false);
  const Cylinder cyl(f.d, f.L);
  double s2 = 0.0, V = 0.0;
  for (int i = 0; i < n_elements; ++i) {
    s2 += cyl.V(i) * cyl.a(i) * cyl.a(i);
    V += cyl.V(i);
  }
  s2 /= V;
  double estimate = W;
  for (int a = 0; a < 3; ++a) {
    const double h = gas.spacing()[a] / (a == 2 ? 25.0 : 4.0);
    const double hat = h * h / 6.0, line = 2.0 * s2 * p[a] * p[a];
    estimate *= std::sqrt((2.0 * hat + line) / (std::cbrt(W * W) * hat + hat + line));
  }
  INFO("a real cylinder reads φs " << real << "; a parcel of W = 8: " << read_back(W, true)
                                   << " with the widened kernel (ratio "
                                   << read_back(W, true) / real << ", Gaussian estimate "
                                   << estimate << "), " << read_back(W, false) << " without");
  CHECK(real > 0.0);
  CHECK(read_back(W, false) == Approx(W * real).epsilon(1e-12));
  CHECK(read_back(W, true) / real == Approx(estimate).epsilon(0.2));

  // the kernel widened is the one in effect: a σ of 0 (the bare CIC, h/√6) widens as the
  // default does (σ = h/√6 of the paper's fine cells); at W = 1 it stays 0
  RiserConfig bare, dflt;
  bare.solids_kernel = {0.0, 0.0, 0.0};
  bare.parcel_weight = dflt.parcel_weight = W;
  for (std::size_t a = 0; a < 3; ++a) {
    CHECK(bare.deposit_kernel()[a] == Approx(dflt.deposit_kernel()[a]).epsilon(1e-12));
    CHECK(bare.deposit_kernel()[a] == Approx(2.0 * bare.fine_spacing(a) / std::sqrt(6.0)));
  }
  bare.parcel_weight = 1.0;
  CHECK(bare.deposit_kernel() == bare.solids_kernel);
}

TEST_CASE("parcels: N/2 parcels of W = 2 give the pressure drop of N cylinders, fixed and "
          "fluidized, and the collision rate per real cylinder of the fluidized bed",
          "[parcel][slow]") {
  constexpr long N = 5000;
  // fixed bed (1 m/s, below U_mf ≈ 1.3–1.6 m/s: Ergun's pressure drop through the bed the
  // cylinders form) and fluidized (2 and 3 m/s: the bed's weight per area, 47.2 Pa, carried by
  // the gas; the collisions those of a granular gas, ν = n σ g). The fixed bed's collision rate
  // is not compared: in a packed bed the pairing's "collisions" are the residual agitation of
  // cylinders at rest (σ(v_z) of a few mm/s), which real beds carry as enduring contacts, and
  // that agitation depends on the noise of the solids field, larger with half the deposits
  // (measured: 3.8 per real cylinder per second at W = 1, 7.7 at W = 2; README "Parcels").
  struct Case {
    double U, end, window;
    bool fluidized;
  };
  for (const Case& k :
       {Case{1.0, 1.2, 0.3, false}, Case{2.0, 2.0, 0.8, true}, Case{3.0, 2.0, 0.8, true}}) {
    const BedRun one = run(bed_case(N, 1.0, k.U, k.end), k.window);
    const BedRun two = run(bed_case(N / 2, 2.0, k.U, k.end), k.window);
    INFO("U = " << k.U << " m/s: Δp " << one.pressure_drop << " (W = 1) against "
                << two.pressure_drop << " Pa (W = 2); collisions per real cylinder "
                << one.collisions_per_real << " against " << two.collisions_per_real
                << " /s; hold-up " << one.holdup << " / " << two.holdup << "; bed height "
                << one.bed_height << " / " << two.bed_height << " m");
    CHECK(two.real_cylinders == one.real_cylinders);
    CHECK(two.holdup == Approx(one.holdup).epsilon(1e-12)); // circulating: the inventory kept
    CHECK(two.pressure_drop == Approx(one.pressure_drop).epsilon(0.05));
    if (k.fluidized) {
      CHECK(one.collisions_per_real > 1.0);
      CHECK(two.collisions_per_real == Approx(one.collisions_per_real).epsilon(0.1));
      CHECK(two.bed_height == Approx(one.bed_height).epsilon(0.1));
    }
  }
}
