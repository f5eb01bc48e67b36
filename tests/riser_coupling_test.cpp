// The coupled riser loop (MODEL.md §7) in-process: conservation (particle count, momentum
// exchange, deposited volume), determinism (seed, thread count), checkpoint/restart bit-for-bit,
// feed/exit bookkeeping, the settled bed with the gas off, and stats-at's sampled steps (with a
// restore between them).
#include <matchstick/coupling/riser.hpp>
#include <matchstick/io/run.hpp>

#include <catch2/catch.hpp>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include <cmath>
#include <sstream>
#include <vector>

using namespace matchstick;
using namespace matchstick::coupling;

namespace {
RiserConfig small_case(long particles = 200) {
  RiserConfig c;
  c.particles = particles;
  c.end_time = 0.2;
  c.write_every = 0;
  c.quiet = true;
  return c;
}
template <class M> void run_steps(Riser<M>& r, long n) {
  for (long s = 0; s < n; ++s) r.step();
}
constexpr double round_off = 1e-12;
} // namespace

TEST_CASE("coupled loop: the gas receives exactly minus the elements' drag momentum") {
  // with the wall function's profile near the side walls (the sound model's) and without it;
  // the explicit drag (the semi-implicit one adds its lag: the next test case)
  std::uint64_t hash[2] = {0, 0};
  Vec3 elements[2];
  for (NearWallKind nw : {NearWallKind::log_law, NearWallKind::cell}) {
    INFO("near-wall " << name_of(nw));
    RiserConfig c = small_case();
    c.near_wall = nw;
    c.implicit_drag = false;
    Riser<SoundModel> r(c);
    r.initialise();
    run_steps(r, 100); // 10 gas steps
    const Vec3 g = r.gas_momentum_received(), e = r.element_momentum_received();
    REQUIRE(e.norm() > 0.0);
    CHECK((g + e).norm() <= round_off * e.norm());
    // and the elements were pushed up by the 5 m/s gas
    CHECK(e.z() > 0.0);
    hash[static_cast<int>(nw)] = r.state_hash();
    elements[static_cast<int>(nw)] = e;
  }
  // the profile acted: elements near the walls see less gas velocity
  CHECK(hash[0] != hash[1]);
  CHECK((elements[0] - elements[1]).norm() > 1e-9 * elements[1].norm());
}

TEST_CASE("coupled loop with the lift: the gas still receives exactly minus the elements'") {
  // the sound model has the lift on (S_L = 1); with S_L = 0 the elements receive another
  // momentum, and both balance the gas to round-off
  RiserConfig on = small_case(), off = small_case();
  on.lift_scale = 2.0; // a larger lift than the default, for a clear difference
  off.lift_scale = 0.0;
  on.implicit_drag = off.implicit_drag = false; // exact: the explicit drag
  Riser<SoundModel> a(on), b(off);
  a.initialise();
  b.initialise();
  run_steps(a, 100);
  run_steps(b, 100);
  const Vec3 ga = a.gas_momentum_received(), ea = a.element_momentum_received();
  const Vec3 gb = b.gas_momentum_received(), eb = b.element_momentum_received();
  REQUIRE(ea.norm() > 0.0);
  CHECK((ga + ea).norm() <= round_off * ea.norm());
  CHECK((gb + eb).norm() <= round_off * eb.norm());
  CHECK((ea - eb).norm() > 1e-6 * eb.norm()); // the lift did act
  CHECK(a.state_hash() != b.state_hash());
}

TEST_CASE(
    "coupled loop, semi-implicit drag (the sound model's): the gas receives minus the "
    "elements' momentum plus the linearisation's lag, which the gas's velocity change gives") {
  RiserConfig c = small_case();
  REQUIRE(c.implicit_drag_on());
  Riser<SoundModel> r(c);
  r.initialise();
  RiserConfig ce = c;
  ce.implicit_drag = false;
  Riser<SoundModel> explicit_run(ce);
  explicit_run.initialise();
  run_steps(r, 100);
  run_steps(explicit_run, 100);
  const Vec3 g = r.gas_momentum_received(), e = r.element_momentum_received();
  REQUIRE(e.norm() > 0.0);
  // the lag K_sg (v⁰ − v) ΔV Δt_gas: not zero (the gas accelerates the cylinders' cells), small
  // against the exchange
  const Vec3 lag = g + e;
  INFO("exchange " << e.transpose() << " N s, lag " << lag.transpose() << " N s");
  CHECK(lag.norm() > round_off * e.norm());
  CHECK(lag.norm() < 0.02 * e.norm());
  // and the scheme is a different run from the explicit one, close to it in this dilute case
  const Vec3 ee = explicit_run.element_momentum_received();
  CHECK(r.state_hash() != explicit_run.state_hash());
  CHECK((e - ee).norm() < 0.02 * ee.norm());
}

TEST_CASE("coupled loop: the void fraction holds the particles' volume at a gas step") {
  Riser<PaperModel> r(small_case());
  r.initialise();
  run_steps(r, 10); // exactly one gas step: deposit_volume at the current positions
  double V_cells = 0;
  for (double v : r.accumulator().V_s) V_cells += v;
  double V_p = 0;
  const auto& P = r.particles();
  for (std::size_t n = 0; n < P.size(); ++n) V_p += 0.25 * pi * P.d[n] * P.d[n] * P.L[n];
  CHECK(V_cells == Approx(V_p).epsilon(round_off));
  // and φg handed to the gas is 1 − V_s/ΔV (no cell is near the packing floor here)
  const double dV = r.grid().cell_volume();
  double solid = 0;
  for (std::size_t c = 0; c < r.grid().cells(); ++c)
    solid += (1.0 - r.gas_solver()->phi_g()[static_cast<Eigen::Index>(c)]) * dV;
  CHECK(solid == Approx(V_p).epsilon(1e-9));
  CHECK(r.counters().phi_g_clamped == 0);
}

TEST_CASE("same seed, same state; another seed, another state; 1 and 2 threads agree") {
  auto hash = [](std::uint64_t seed, int threads) {
#if defined(_OPENMP)
    omp_set_num_threads(threads);
#endif
    RiserConfig c = small_case();
    c.seed = seed;
    c.threads = threads;
    Riser<SoundModel> r(c);
    r.initialise();
    run_steps(r, 60);
    return r.state_hash();
  };
  const auto h1 = hash(7, 1);
  CHECK(hash(7, 1) == h1);
  CHECK(hash(8, 1) != h1);
  CHECK(hash(7, 2) == h1);
#if defined(_OPENMP)
  omp_set_num_threads(1);
#endif
}

TEST_CASE("a step after a gas step takes the gas step's solids deposit as its own, bit for bit") {
  // Riser::deposit_sources deposits the solids field with all its moments and the next pack()
  // reuses it; touching the particles through the non-const accessor makes pack() deposit
  // afresh. Both must give the same state, on the default grid and on a finer one whose kernel
  // diffuses the deposit.
  for (const bool fine : {false, true}) {
    RiserConfig c = small_case(1500);
    if (fine) c.deposition_refinement = {8, 8, 50};
    const auto hash = [&c](bool afresh) {
      Riser<SoundModel> r(c);
      r.initialise();
      for (int s = 0; s < 45; ++s) {
        if (afresh) (void)r.particles(); // the non-const accessor: the field is deposited anew
        r.step();
      }
      return r.state_hash();
    };
    CHECK(hash(false) == hash(true));
  }
}

TEST_CASE("checkpoint and restart continue bit-for-bit") {
  for (const char* model : {"sound", "paper"}) {
    INFO(model);
    RiserConfig c = small_case();
    set_key(c, "model", model);
    c.stats_every = 0.01;
    c.stats_from = 0.0;
    auto check = [&](auto tag) {
      using M = decltype(tag);
      Riser<M> a(c);
      a.initialise();
      run_steps(a, 45); // mid gas step: the accumulators are part of the state
      const std::string bytes = a.checkpoint_bytes();
      const std::uint64_t instants_then = a.orientation().instants();
      run_steps(a, 55);
      Riser<M> b(c);
      b.restore(bytes);
      run_steps(b, 55);
      CHECK(b.state_hash() == a.state_hash());
      CHECK(b.counters().particle_collisions == a.counters().particle_collisions);
      CHECK(b.counters().adhesive_impulses == a.counters().adhesive_impulses);
      if (c.model == ModelKind::paper) CHECK(a.counters().adhesive_impulses > 0); // Smith's
      CHECK(b.orientation().instants() == a.orientation().instants());
      // the checkpoint holds the gas solver's state, not a history of every gas step: its size
      // grows with the run only by the per-instant orientation counts (a time and
      // n_groups × n_theta_bins counts per instant; the particle count is fixed in circulating
      // mode)
      const std::size_t per_instant =
          sizeof(double) + sizeof(std::uint64_t) * OrientationStatistics::n_groups * n_theta_bins;
      CHECK(a.orientation().instants() > instants_then);
      CHECK(a.checkpoint_bytes().size() ==
            bytes.size() + (a.orientation().instants() - instants_then) * per_instant);
      // the streamed checkpoint is the same bytes (larger than its 64 KB buffer)
      CHECK(bytes.size() > (1u << 16));
      std::ostringstream streamed;
      a.write_checkpoint(streamed);
      CHECK(streamed.str() == a.checkpoint_bytes());
      // the streamed state hash is FNV-1a of the checkpoint's state bytes written for hashing
      ByteWriter w;
      w.put(std::uint64_t{1});
      ByteWriter hw(ByteWriter::hash_only);
      hw.put(std::uint64_t{1});
      CHECK(hw.hash() == fnv1a(w.bytes().data(), w.bytes().size()));
      CHECK(hw.hash() == w.hash());
      // a checkpoint of another case is refused
      RiserConfig other = c;
      other.particles = c.particles + 1;
      Riser<M> x(other);
      CHECK_THROWS_AS(x.restore(bytes), InputError);
      CHECK_THROWS_AS(x.restore(bytes.substr(0, bytes.size() / 2)), std::exception);
    };
    if (c.model == ModelKind::paper)
      check(PaperModel{});
    else
      check(SoundModel{});
  }
}

TEST_CASE("feed and exit bookkeeping: in = out + inside; circulating keeps the inventory") {
  // a strong gas (12 m/s, twice the terminal velocity) carries the cylinders out quickly
  RiserConfig c = small_case(150);
  c.inlet_velocity = 12.0;
  c.riser = {0.5, 0.5, 1.0};
  c.grid = {5, 5, 10};
  c.dt = 5e-4;
  c.gas_every = 10;
  SECTION("open top") {
    c.circulating = false;
    Riser<SoundModel> r(c);
    r.initialise();
    run_steps(r, 3000); // 1.5 s
    const auto& n = r.counters();
    CHECK(n.fed == 150);
    CHECK(n.exited > 0);
    CHECK(n.fed == n.exited + r.particles().size());
    CHECK(r.exit_times().total() == n.exited);
    CHECK(r.feed_times().size() == r.particles().size());
    // the fastest possible exit: 0.9 m at no more than gas speed + free-fall bound
    for (int g = 0; g < n_regions; ++g)
      if (r.exit_times().count(g)) CHECK(r.exit_times().mean(g) > 0.9 / 30.0);
  }
  SECTION("circulating") {
    Riser<SoundModel> r(c);
    r.initialise();
    run_steps(r, 3000);
    const auto& n = r.counters();
    CHECK(r.particles().size() == 150);
    CHECK(n.exited > 0);
    CHECK(n.fed == 150 + n.exited);
    CHECK(r.exit_times().total() == n.exited);
    // identities survive re-feeding: still 0..149 once each
    std::vector<int> seen(150, 0);
    for (auto id : r.particles().id) ++seen.at(id);
    for (int s : seen) CHECK(s == 1);
    // every cylinder is inside the box (re-fed ones at the base)
    for (const auto& x : r.particles().x_w) CHECK(r.grid().contains(x));
  }
}

TEST_CASE("settled bed: with the gas off every cylinder comes to rest on the bottom", "[slow]") {
  // Rigid cylinders on a rigid floor have no rolling resistance: a cylinder lying flat can roll
  // without slip for ever (no model in the library dissipates pure rolling; it loses energy only
  // at the side walls and in collisions). "At rest" is therefore asserted as: at rest vertically
  // and no lasting slip at the floor contact (within the g Δt jitter of one step of free fall
  // against the floor), and the translational kinetic energy down to a few percent of its peak.
  RiserConfig c = small_case(200);
  c.gas_phase_on = false;
  c.feed_layer = 0.3;
  Riser<SoundModel> r(c);
  r.initialise();
  const double dt = c.dt;
  const auto& P = r.particles();
  auto kinetic = [&] {
    double E = 0;
    for (std::size_t n = 0; n < P.size(); ++n) E += 0.5 * P.mass[n].m * P.u_w[n].squaredNorm();
    return E;
  };
  double E_peak = 0;
  const double v_jitter = 3.0 * g_standard * dt; // three steps of free fall
  const auto slip = [&](std::size_t n) {
    return (P.u_w[n] + P.omega_w(n).cross(Vec3(0, 0, -0.5 * P.d[n]))).norm();
  };
  // Slip at the floor contact is transient: a rolling cylinder that bounces off a side wall slips
  // until floor friction restores rolling, within v/(3 μ g) ≈ 0.01 s for 0.1 m/s (a flat
  // cylinder: J = m r²/2 about its axis). Over the last 0.2 s, no slip episode lasts 0.1 s.
  std::vector<int> slipping(P.size(), 0), longest(P.size(), 0);
  for (int s = 0; s < 2000; ++s) { // 2 s: the drop from 0.3 m takes 0.25 s
    r.step();
    E_peak = std::max(E_peak, kinetic());
    if (s >= 1800)
      for (std::size_t n = 0; n < P.size(); ++n) {
        slipping[n] = slip(n) < v_jitter ? 0 : slipping[n] + 1;
        longest[n] = std::max(longest[n], slipping[n]);
      }
  }
  REQUIRE(P.size() == 200);
  CHECK(r.counters().exited == 0);
  CHECK(r.counters().escapes == 0);
  CHECK(kinetic() < 0.02 * E_peak);
  for (std::size_t n = 0; n < P.size(); ++n) {
    INFO("particle " << n << " x = " << P.x_w[n].transpose() << " u = " << P.u_w[n].transpose());
    // on the bottom, lying flat (centroid within a quarter diameter of resting height d/2)
    CHECK(P.x_w[n].z() <= 0.75 * P.d[n]);
    CHECK(std::abs(P.u_w[n].z()) < v_jitter);
    // no lasting slip at the floor contact (rest or rolling, or a wall bounce recovering)
    CHECK(longest[n] < 100);
    // no element overlaps a wall by more than its radius
    const Vec3 p = P.axis(n);
    const double r_el = 0.5 * P.d[n];
    const double reach_z = 0.5 * P.L[n] * std::abs(p.z()) + r_el * std::sqrt(1 - p.z() * p.z());
    CHECK(P.x_w[n].z() - reach_z >= -r_el);
    for (int a = 0; a < 2; ++a) {
      const double reach = 0.5 * P.L[n] * std::abs(p[a]) + r_el * std::sqrt(1 - p[a] * p[a]);
      CHECK(P.x_w[n][a] - reach >= -r_el);
      CHECK(P.x_w[n][a] + reach <= c.riser[static_cast<std::size_t>(a)] + r_el);
    }
  }
}

TEST_CASE("stats-at samples exactly the steps of its instants, once each, across a restore") {
  RiserConfig c = small_case(60);
  c.end_time = 0.1;
  // 0.0004 s: the nearest step end is the initial state, so step 1; 0.0336: step 34; 0.1: the last
  c.stats_at = {0.0004, 0.0336, 0.05, 0.1};
  REQUIRE_NOTHROW(validate(c));
  const std::vector<std::int64_t> expected{1, 34, 50, 100};
  Riser<SoundModel> a(c);
  a.initialise();
  CHECK(std::isnan(a.mean_pressure_drop())); // no instant yet
  CHECK(std::isnan(a.mean_bed_height()));
  std::vector<std::int64_t> sampled;
  std::string at_50;
  double dp_sum = 0.0, z90_sum = 0.0; // the bed's figures at the sampled steps, summed here
  for (int s = 0; s < 100; ++s) {
    const auto before = a.orientation().instants();
    a.step();
    if (a.orientation().instants() != before) {
      sampled.push_back(a.counters().step);
      dp_sum += a.gas_solver()->pressure_drop();
      z90_sum += bed_state(a.particles(), a.grid(), c.riser[2]).height_m;
    }
    CHECK(a.orientation().instants() - before <= 1);
    if (a.counters().step == 50) at_50 = a.checkpoint_bytes(); // just after a sampled step
  }
  CHECK(sampled == expected);
  CHECK(a.orientation().instants() == 4);
  CHECK(a.orientation().total(OrientationStatistics::all) == 4 * 60); // circulating: N each
  CHECK(a.statistics_instants() == c.stats_at);
  // the regime map's figures: the means over exactly those instants
  CHECK(a.mean_pressure_drop() == dp_sum / 4.0);
  CHECK(a.mean_bed_height() == z90_sum / 4.0);
  CHECK(a.mean_pressure_drop() != a.gas_solver()->pressure_drop()); // not the end state's
  // continued from step 50: only the steps after it are sampled, the total is the same bit for bit
  Riser<SoundModel> b(c);
  b.restore(at_50);
  CHECK(b.orientation().instants() == 3);
  CHECK(b.statistics_instants() == std::vector<double>{0.0004, 0.0336, 0.05});
  std::vector<std::int64_t> after;
  while (b.counters().step < 100) {
    const auto before = b.orientation().instants();
    b.step();
    if (b.orientation().instants() != before) after.push_back(b.counters().step);
  }
  CHECK(after == std::vector<std::int64_t>{100});
  CHECK(b.state_hash() == a.state_hash());
  CHECK(b.orientation().raw_counts() == a.orientation().raw_counts());
  CHECK(b.orientation().raw_theta_sum() == a.orientation().raw_theta_sum());
  CHECK(b.mean_pressure_drop() == a.mean_pressure_drop());
  CHECK(b.mean_bed_height() == a.mean_bed_height());
  // a checkpoint of the layout before those sums (magic MATCHST5, its first byte '5' as written
  // in little-endian order) is refused, naming it
  REQUIRE(at_50.compare(0, 8, "6TSHCTAM") == 0);
  std::string old = at_50;
  old[0] = '5';
  Riser<SoundModel> o(c);
  CHECK_THROWS_WITH(o.restore(old), Catch::Contains("MATCHST5"));
  // periodic sampling is unchanged: every 0.05 s from stats-from, and no instants listed
  RiserConfig p = small_case(60);
  p.end_time = 0.1;
  Riser<SoundModel> q(p);
  q.initialise();
  run_steps(q, 100);
  CHECK(q.orientation().instants() == 2); // 0.05 (half the end time) and 0.1
  CHECK(q.statistics_instants().empty());
}

TEST_CASE("the resume command of a stats-at run gives the list, not the unused periodic keys") {
  RiserConfig c = small_case(60);
  c.end_time = 0.3; // stats-from's value in effect (0.15) differs from the default's (2)
  c.stats_at = {0.1, 0.2};
  const std::string cmd = io::detail::resume_command(c, "/tmp/ck.bin", "/tmp/out");
  INFO(cmd);
  CHECK(cmd.find(" --stats-at 0.1,0.2 ") != std::string::npos);
  CHECK(cmd.find("--stats-from") == std::string::npos); // it would be refused beside stats-at
  CHECK(cmd.find("--stats-every") == std::string::npos);
  c.stats_at.clear();
  CHECK(io::detail::resume_command(c, "/tmp/ck.bin", "/tmp/out").find(" --stats-from 0.15 ") !=
        std::string::npos);
}
