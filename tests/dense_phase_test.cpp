// Validation of the dense phase (issue 12; MODEL.md §9) against references computed here from
// correlations, not from the code's own output: the poured bed at random close packing, the
// fixed-bed pressure drop and the minimum fluidization velocity of Ergun (1952) beside the
// correlation of Wen & Yu (1966), the bed expansion of Richardson & Zaki (1954) with Garside &
// Al-Dibouni's (1977) exponent, and the paper's 5 m/s case as a fluidized bed, 6.5 m/s carried up.
// Release, tagged [slow] (each case runs the riser with 5000 cylinders for 1–3 s of simulated
// time).
//
// The cylinders (MODEL.md §9): d = 4 mm, L = 32 mm, ρs = 600 kg/m³ in the paper's air.
//   V_p = π d² L/4 = 4.02e-7 m³, d_v = (6 V_p/π)^⅓ = 9.16 mm, S = π d L + π d²/2,
//   sphericity Φ = π d_v²/S = 0.617, d_sv = 6 V_p/S = Φ d_v = 5.65 mm,
//   Ar = d_v³ ρg (ρs − ρg) g/μ² = 1.66e7,
//   Wen–Yu: Re_mf = √(33.7² + 0.0408 Ar) − 33.7 = 790, U_mf = Re_mf μ/(ρg d_v) = 1.30 m/s.
#include <matchstick/coupling/riser.hpp>
#include <matchstick/forces/settling_cylinder.hpp>

#include <catch2/catch.hpp>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace matchstick;
using namespace matchstick::coupling;

namespace {

constexpr double d = 0.004, RT = 8.0, L = RT * d, rho_s = 600.0;
const Gas air{};
const double V_p = 0.25 * pi * d * d * L;
const double d_v = std::cbrt(6.0 * V_p / pi);
const double S = pi * d * L + 0.5 * pi * d * d;
const double Phi = pi * d_v * d_v / S;
const double d_sv = 6.0 * V_p / S;
const double A = 0.25; // riser cross-section [m²]
constexpr long N = 5000;

double weight_per_area() { return N * V_p * (rho_s - air.rho) * 9.81 / A; }

RiserConfig bed_case(double U, double end_time) {
  RiserConfig c;
  c.particles = N;
  c.inlet_velocity = U;
  c.end_time = end_time;
  c.write_every = 0;
  c.quiet = true;
#if defined(_OPENMP)
  c.threads = std::max(1, omp_get_max_threads());
#endif
  return c;
}

struct BedRun {
  double pressure_drop = 0.0; ///< the gas pressure drop, averaged over the last 0.3 s [Pa]
  double mean_z = 0.0;        ///< mean centroid height, averaged likewise [m]
  BedState state;             ///< at the end
  double max_phi_s = 0.0;
  std::uint64_t exits = 0;
  std::uint64_t collisions = 0; ///< particle pairs collided over the run
};

BedRun run(const RiserConfig& c, double average_over = 0.3) {
  Riser<SoundModel> r(c);
  r.initialise();
  const auto steps = r.steps_for(c.end_time), avg_from = r.steps_for(c.end_time - average_over);
  BedRun out;
  int samples = 0;
  for (std::int64_t s = 0; s < steps; ++s) {
    r.step();
    if (s >= avg_from && s % 10 == 0) {
      out.pressure_drop += r.gas_solver() ? r.gas_solver()->pressure_drop() : 0.0;
      double z = 0.0;
      for (const auto& x : r.particles().x_w) z += x.z();
      out.mean_z += z / static_cast<double>(r.particles().size());
      ++samples;
    }
  }
  out.pressure_drop /= samples;
  out.mean_z /= samples;
  out.state = bed_state(r.particles(), r.grid(), c.riser[2]);
  out.max_phi_s = r.solids().max_phi_s();
  out.exits = r.counters().exited;
  out.collisions = r.counters().particle_collisions;
  return out;
}

/// The solid fraction of a bed of height H = 2 z̄ (a uniform layer from the floor).
double bed_phi_s(double mean_z) { return N * V_p / (A * 2.0 * mean_z); }

/// Ergun (1952): Δp/H for superficial velocity U through a bed of voidage ε, on d_sv.
double ergun_gradient(double U, double eps) {
  return 150.0 * air.mu * U * (1 - eps) * (1 - eps) / (eps * eps * eps * d_sv * d_sv) +
         1.75 * air.rho * U * U * (1 - eps) / (eps * eps * eps * d_sv);
}

double wen_yu_U_mf() {
  const double Ar = d_v * d_v * d_v * air.rho * (rho_s - air.rho) * 9.81 / (air.mu * air.mu);
  const double Re_mf = std::sqrt(33.7 * 33.7 + 0.0408 * Ar) - 33.7;
  return Re_mf * air.mu / (air.rho * d_v);
}

} // namespace

TEST_CASE("dense phase: the cylinders' numbers of MODEL.md §9", "[dense]") {
  CHECK(V_p == Approx(4.02e-7).epsilon(1e-3));
  CHECK(d_v == Approx(9.16e-3).epsilon(1e-3));
  CHECK(Phi == Approx(0.617).epsilon(2e-3));
  CHECK(d_sv == Approx(5.65e-3).epsilon(1e-3));
  CHECK(wen_yu_U_mf() == Approx(1.30).epsilon(0.01));
  CHECK(weight_per_area() == Approx(47.2).epsilon(0.01));
}

TEST_CASE("dense phase (a): poured with the gas off, the bed stands at random close packing",
          "[dense][slow]") {
  RiserConfig c = bed_case(5.0, 1.5);
  c.gas_phase_on = false;
  const BedRun b = run(c);
  const double phi_cp = random_close_packing_rods(RT);
  const double phi_bed = bed_phi_s(b.mean_z);
  INFO("bed solid fraction " << phi_bed << ", random close packing " << phi_cp
                             << ", largest fine-cell φs " << b.max_phi_s);
  CHECK(std::fabs(phi_bed - phi_cp) <= 0.1 * phi_cp);
  // the bed height agrees with N V_p/(A φs): the 90th percentile of a uniform layer is 0.9 H
  CHECK(b.state.height_m == Approx(0.9 * N * V_p / (A * phi_bed)).epsilon(0.15));
  // not one overlapping layer: most cylinders are off the floor, no cell far past packing
  CHECK(b.state.on_distributor < 0.5);
  CHECK(b.max_phi_s < 1.25 * phi_cp);
  // and at rest
  CHECK(b.state.sigma_vz < 0.05);
}

TEST_CASE("dense phase (b): Ergun below U_mf, the bed weight above; U_mf", "[dense][slow]") {
  const double W = weight_per_area();
  // fixed bed: the pressure drop is Ergun's through the bed the cylinders form
  double dp[2], eps_bed[2], U[2] = {0.5, 1.0};
  for (int k = 0; k < 2; ++k) {
    const BedRun b = run(bed_case(U[k], 1.2));
    dp[k] = b.pressure_drop;
    const double H = 2.0 * b.mean_z;
    eps_bed[k] = 1.0 - bed_phi_s(b.mean_z);
    INFO("U = " << U[k] << " m/s: Δp = " << dp[k] << " Pa, ε = " << eps_bed[k] << ", Ergun "
                << ergun_gradient(U[k], eps_bed[k]) * H << " Pa");
    CHECK(dp[k] == Approx(ergun_gradient(U[k], eps_bed[k]) * H).epsilon(0.2));
    CHECK(dp[k] < W);
  }
  // fluidized: the bed's weight per area (time-averaged over the last 0.8 s: the expanded bed
  // breathes, and the pressure drop follows its net vertical acceleration)
  for (double u : {2.0, 3.0}) {
    const BedRun b = run(bed_case(u, 2.0), 0.8);
    INFO("U = " << u << " m/s: Δp = " << b.pressure_drop << " Pa, W/A = " << W << " Pa");
    CHECK(b.pressure_drop == Approx(W).epsilon(0.1));
  }
  // U_mf: where the fixed-bed line Δp = a U + b U² (Ergun's form, through the two points) reaches
  // W. Reference: Ergun's own U_mf for the bed the cylinders formed (ε_mf its voidage at 1 m/s,
  // d_sv): Wen & Yu's correlation is this with their average 1/(Φ ε_mf³) ≈ 14 and
  // (1 − ε_mf)/(Φ² ε_mf³) ≈ 11; here 1/(Φ ε³) ≈ 11 (a bed looser than their average), so their
  // generic 1.30 m/s lies below it. The criterion: within 20 % of Wen–Yu.
  const double b2 = (dp[1] / U[1] - dp[0] / U[0]) / (U[1] - U[0]);
  const double a1 = dp[0] / U[0] - b2 * U[0];
  const double U_mf = (-a1 + std::sqrt(a1 * a1 + 4.0 * b2 * W)) / (2.0 * b2);
  const double eps_mf = eps_bed[1];
  const double H_mf = N * V_p / (A * (1.0 - eps_mf));
  // Ergun: ergun_gradient(U, ε) H = W, by bisection
  double lo = 0.0, hi = 10.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ergun_gradient(mid, eps_mf) * H_mf < W ? lo : hi) = mid;
  }
  const double U_mf_ergun = 0.5 * (lo + hi);
  INFO("U_mf = " << U_mf << " m/s; Ergun at the bed's ε_mf = " << eps_mf << ": " << U_mf_ergun
                 << " m/s; Wen–Yu's correlation " << wen_yu_U_mf()
                 << " m/s, 1/(Φ ε³) = " << 1.0 / (Phi * eps_mf * eps_mf * eps_mf));
  CHECK(U_mf == Approx(U_mf_ergun).epsilon(0.1));
  CHECK(U_mf > wen_yu_U_mf()); // the direction the groups say (see above)
  CHECK(U_mf < 1.2 * wen_yu_U_mf());
}

TEST_CASE("dense phase (c): expansion between U_mf and U_t follows Richardson–Zaki",
          "[dense][slow]") {
  // U_t: the model's own free cylinder settling in still air (broadside with the pitching torque)
  SettlingCase sc;
  sc.d = d;
  sc.L = L;
  sc.rho_s = rho_s;
  sc.q0 = Quat(Eigen::AngleAxisd(0.25 * pi, Vec3::UnitX())); // released at 45°
  const double U_t = settle(sc, HolzerSommerfeldDrag{}, MunkPitchingTorque{}).u_terminal;
  CHECK(U_t == Approx(5.9).epsilon(0.02)); // MODEL.md §2: broadside 5.9–6.0 m/s
  const double Re_t = air.rho * U_t * d_v / air.mu;
  // Garside & Al-Dibouni (1977): (5.1 − n)/(n − 2.7) = 0.1 Re_t^0.9
  const double q = 0.1 * std::pow(Re_t, 0.9);
  const double n = (5.1 + 2.7 * q) / (1.0 + q);
  INFO("U_t = " << U_t << " m/s, Re_t = " << Re_t << ", n = " << n);
  for (double U : {3.0, 4.0}) {
    const BedRun b = run(bed_case(U, 2.0));
    const double eps = 1.0 - bed_phi_s(b.mean_z);
    const double eps_rz = std::pow(U / U_t, 1.0 / n);
    INFO("U = " << U << " m/s: ε = " << eps << ", Richardson–Zaki " << eps_rz);
    CHECK(eps == Approx(eps_rz).epsilon(0.1));
  }
}

TEST_CASE("dense phase (d, e): the paper's 5 m/s case is a fluidized bed over its distributor; "
          "6.5 m/s circulates; the uniform inlet holds the bed down",
          "[dense][slow]") {
  const double packed = N * V_p / (A * random_close_packing_rods(RT));
  // the paper's case as the driver runs it: 5 m/s, 5 s, the sound model's distributor (K = 1:
  // ½ ρ K U² = 15 Pa, 0.32 of the bed's weight per area, GasInlet::distributor_loss)
  const BedRun b = run(bed_case(5.0, 5.0));
  INFO("bed height " << b.state.height_m << " m (packed " << packed << " m), σ(v_z) "
                     << b.state.sigma_vz << " m/s, on the distributor " << b.state.on_distributor
                     << ", upper half " << b.state.upper_half << ", exits " << b.exits
                     << " in 5 s");
  CHECK(b.state.height_m > 5.0 * packed);
  CHECK(b.state.sigma_vz > 0.1);
  CHECK(b.state.on_distributor < 0.25);
  CHECK(b.state.upper_half > 0.01); // some reach the upper half of the riser
  // 6.5 m/s, above the terminal velocity: the bed is carried up and out (the first cylinders
  // reach the top after about 3 s, at the slip of 0.6 m/s against 5.9 m/s)
  const BedRun fast = run(bed_case(6.5, 4.0));
  INFO("6.5 m/s: exits " << fast.exits << ", upper half " << fast.state.upper_half);
  CHECK(fast.exits > 0);
  CHECK(fast.state.upper_half > 0.25);
  // the control: the uniform inlet (K → ∞, the paper's boundary condition) forbids the gas
  // maldistribution, and below U_t (5.9 m/s broadside) the bed stays low and nothing reaches the
  // upper half; what lifts the cylinders above is the gas the weak distributor lets through the
  // columns with fewer of them
  RiserConfig uc = bed_case(5.0, 5.0);
  uc.distributor_loss = 0.0;
  const BedRun uniform = run(uc);
  INFO("5 m/s, uniform inlet: bed height " << uniform.state.height_m << " m, upper half "
                                           << uniform.state.upper_half);
  CHECK(uniform.state.height_m > 5.0 * packed);
  CHECK(uniform.state.upper_half == 0.0);
  CHECK(b.state.height_m > 3.0 * uniform.state.height_m);
  // a prescribed non-uniform inlet of the same mean (the central 3 × 3 columns at 8.6 m/s, above
  // U_t, the rest at 3 m/s) carries cylinders up as well
  RiserConfig jc = bed_case(5.0, 3.0);
  jc.inlet_jet_excess = 0.4;
  const BedRun jet = run(jc);
  INFO("5 m/s with the jet: exits " << jet.exits << ", upper half " << jet.state.upper_half
                                    << ", bed height " << jet.state.height_m << " m");
  CHECK(jet.state.upper_half > 0.01);
  CHECK(jet.state.height_m > 4.0 * uniform.state.height_m);
}

TEST_CASE("dense phase (g): a finer deposition grid keeps the solids kernel, and the bed with it",
          "[dense][slow]") {
  // At 2.5 m/s (a bed fluidized near U_mf, where the particle stress acts). With the bare CIC the
  // kernel narrows with the fine cells and the stress's noise cools the bed: on 8 x 8 x 25 fine
  // cells per gas cell (12.5 mm across) the collision rate per cylinder was 25 against 34 1/s on
  // the default 4 x 4 x 25 in session 13, 26.3 against 31.8 now, without the packing reaction
  // (with the stress off, 42.6 and 42.9: the stress is what moved). The kernel of
  // solids_field.hpp keeps σ of the default's CIC on the finer grid (diffusion-based coarse
  // graining): the rates must then agree within 10 % in the sound model, and the bare CIC's must
  // not. The control runs without the reaction, where the cooling it controls for is largest;
  // with the reaction, which moves the bed's cylinders together, the bare CIC cooled the bed by
  // only 10 % (30.1 against 33.6), too near the criterion to assert.
  const auto rate = [](const BedRun& b, double t) {
    return 2.0 * static_cast<double>(b.collisions) / static_cast<double>(N) / t;
  };
  constexpr double t = 1.5;
  RiserConfig base = bed_case(2.5, t);
  const BedRun coarse = run(base);
  RiserConfig fine = base;
  fine.deposition_refinement = {8, 8, 25};
  const BedRun kernel = run(fine);
  RiserConfig base_lost = base, bare_lost = fine;
  base_lost.packing_reaction = false;
  bare_lost.packing_reaction = false;
  bare_lost.solids_kernel = {0.0, 0.0, 0.0};
  const BedRun coarse_lost = run(base_lost), bare = run(bare_lost);
  const double r0 = rate(coarse, t), rk = rate(kernel, t), r0_lost = rate(coarse_lost, t),
               rb = rate(bare, t);
  INFO("collisions per cylinder per s: default grid " << r0 << ", 8,8,25 with the kernel " << rk
                                                      << "; without the reaction, default grid "
                                                      << r0_lost << ", 8,8,25 bare CIC " << rb);
  INFO("mean height [m]: " << coarse.mean_z << ", " << kernel.mean_z);
  INFO("pressure drop [Pa]: " << coarse.pressure_drop << ", " << kernel.pressure_drop << " (weight "
                              << weight_per_area() << ")");
  CHECK(std::fabs(rk / r0 - 1.0) < 0.10);
  CHECK(rb / r0_lost < 0.90);
  CHECK(std::fabs(kernel.mean_z / coarse.mean_z - 1.0) < 0.15);
  CHECK(kernel.pressure_drop == Approx(coarse.pressure_drop).epsilon(0.10));
}

TEST_CASE("dense phase (h): a bed deeper than its gas cells stays fluidized with the semi-implicit "
          "drag; the explicit drag runs away",
          "[dense][slow]") {
  // 800 cylinders in a 0.1 x 0.1 m riser on 2 x 2 x 20 cells of 50 mm, at the paper's 5 m/s:
  // packed 68 mm deep, so the first gas layer is all bed (φg ≈ 0.55). There K_sg ≈ 1500
  // kg/(m³ s), and the gas's own relaxation time φg ρg / K_sg is about 0.4 ms, a tenth of
  // Δt_gas = 4 ms. An explicit drag then overshoots (its stability needs Δt_gas K_sg/(φg ρg) < 2,
  // half that for the inertial, ∝ |u| part) and the gas runs away within a few gas steps, as the
  // 20 000-cylinder bed on 10 x 10 x 60 cells did; the semi-implicit drag is stable at any
  // Δt_gas (phases.hpp gas_sources). The reference is the bed's weight per area, which the
  // fluidized bed's pressure drop must carry once its first launch has fallen back (about 1 s).
  constexpr long n = 800;
  constexpr double A_small = 0.01, U = 5.0, t_end = 1.5, t_avg = 0.4;
  RiserConfig c = bed_case(U, t_end);
  c.riser = {0.1, 0.1, 1.0};
  c.grid = {2, 2, 20};
  c.particles = n;
  c.dt = 4e-4;
  const double weight = n * V_p * (rho_s - air.rho) * 9.81; // [N]
  const double packed = n * V_p / (A_small * random_close_packing_rods(RT));
  REQUIRE(packed > c.riser[2] / static_cast<double>(c.grid[2])); // the bed fills a gas layer

  const auto max_speed = [](const Riser<SoundModel>& r) {
    double v = 0.0;
    for (const auto& u : r.particles().u_w) v = std::max(v, u.norm());
    return v;
  };
  { // explicit: runs away within 0.1 s (the collisions refuse the speeds, or they exceed 50 m/s).
    // Without the packing reaction: with it this small bed survived the explicit drag for 0.6 s
    // (its cylinders push on one another, so the bed answers the gas as one body), while the
    // 20 000-cylinder bed on 10 x 10 x 60 cells at 5 m/s still ran away within 0.3 s.
    RiserConfig e = c;
    e.implicit_drag = false;
    e.packing_reaction = false;
    Riser<SoundModel> r(e);
    r.initialise();
    bool ran_away = false;
    try {
      for (std::int64_t s = 0; s < r.steps_for(0.1) && !ran_away; ++s) {
        r.step();
        ran_away = max_speed(r) > 50.0;
      }
    } catch (const std::exception& ex) { // the refusal must name the runaway, not another fault
      const std::string what = ex.what();
      INFO("explicit: " << what);
      ran_away =
          what.find("run away") != std::string::npos || what.find("diverg") != std::string::npos;
      CHECK(ran_away);
    }
    CHECK(ran_away);
  }
  Riser<SoundModel> r(c);
  r.initialise();
  const auto avg_from = r.steps_for(t_end - t_avg), steps = r.steps_for(t_end);
  double dp = 0.0, vmax = 0.0, vmax_late = 0.0; // the largest speed; after the start-up
  const auto start_up = r.steps_for(0.2);
  int samples = 0;
  Vec3 e0 = Vec3::Zero(), g0 = Vec3::Zero();
  for (std::int64_t s = 0; s < steps; ++s) {
    r.step();
    const double v = max_speed(r);
    vmax = std::max(vmax, v);
    if (s >= start_up) vmax_late = std::max(vmax_late, v);
    if (s + 1 == avg_from) {
      e0 = r.element_momentum_received();
      g0 = r.gas_momentum_received();
    }
    if (s >= avg_from && s % 10 == 0) {
      dp += r.gas_solver()->pressure_drop();
      ++samples;
    }
  }
  dp /= samples;
  const Vec3 de = r.element_momentum_received() - e0, dg = r.gas_momentum_received() - g0;
  const BedState b = bed_state(r.particles(), r.grid(), c.riser[2]);
  INFO("pressure drop " << dp << " Pa, weight per area " << weight / A_small << " Pa; largest "
                        << "speed " << vmax << " m/s (" << vmax_late << " after 0.2 s); bed height "
                        << b.height_m << " m (packed " << packed << " m), sigma(v_z) " << b.sigma_vz
                        << " m/s; exchange over "
                        << "the window " << de.z() << " N s, the lag " << (dg + de).z() << " N s");
  // never the explicit run's speeds (it is stopped at 50 m/s above), and once the start-up's
  // launch of the packed bed is over, no faster than about the gas through the bed, U/φg ≈ 2U
  CHECK(vmax < 50.0);
  CHECK(vmax_late < 2.0 * U);
  CHECK(dp == Approx(weight / A_small).epsilon(0.10));
  CHECK(b.height_m > 2.0 * packed);
  CHECK(b.sigma_vz > 0.1);
  // the gas receives minus the elements' impulse plus the linearisation's lag
  // K_sg (v⁰ − v) ΔV Δt_gas, which is small against the exchange once the start-up is over
  CHECK(std::fabs((dg + de).z()) < 0.01 * de.z());
}

TEST_CASE("dense phase (i): the gas carries a fluidized bed's weight; the packing correction's "
          "reaction goes to the cylinders around, not nowhere",
          "[dense][slow]") {
  // 800 cylinders in a 0.1 x 0.1 m riser on 2 x 2 x 20 cells of 50 mm at 3 m/s (U/U_mf ≈ 2,
  // Wen–Yu): a fluidized bed, whose time-averaged pressure drop is its weight per area. Without
  // the reaction (the MP-PIC limiter alone) the corrections bore 30–43 % of it from inside the
  // bed, and the gas only the rest, at a steady pressure drop of 0.67 of the weight
  // (solids_field.hpp, "The reaction"). With it the gas bears about 0.89 of the weight. This
  // bed breathes (it lands on the distributor every few tenths of a second), so a window of 1 s
  // scatters by ±3 % with any change that moves its trajectory (0.89 and 0.92 for two versions
  // of the same rule); the average is over 3 s. The rest, about a tenth, rests on the
  // distributor (the cylinders' vertical momentum budget over 4 s: the gas 0.906, the
  // distributor's collisions 0.077 and the packing correction's share at the floor 0.022, the side
  // walls 0.003; 4 % of the cylinders touch the distributor at any time: the bed lands on it as it
  // breathes, and cylinders left below the lifted bed, at half their terminal velocity, fall onto
  // it; README, "The dense phase" (i)), so the criterion is 15 %, not 10 %.
  constexpr long n = 800;
  constexpr double A_small = 0.01, t_end = 3.6, t_avg = 3.0;
  RiserConfig c = bed_case(3.0, t_end);
  c.riser = {0.1, 0.1, 1.0};
  c.grid = {2, 2, 20};
  c.particles = n;
  c.dt = 4e-4;
  const double weight = n * V_p * (rho_s - air.rho) * 9.81 / A_small; // [Pa]
  const auto mean_dp = [&](bool reaction) {
    RiserConfig rc = c;
    rc.packing_reaction = reaction;
    return run(rc, t_avg).pressure_drop;
  };
  const double with = mean_dp(true), without = mean_dp(false);
  INFO("pressure drop over the last " << t_avg << " s: with the reaction " << with
                                      << " Pa, without " << without << " Pa; weight " << weight
                                      << " Pa per area");
  CHECK(with == Approx(weight).epsilon(0.15));
  CHECK(without < 0.8 * weight);
}
