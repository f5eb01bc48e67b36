// Tests that the coupled riser step allocates no heap memory once warmed up (issue 11 item 3: "no
// allocation per step anywhere"): Riser<SoundModel>::step() of the paper's case — interpolation,
// element forces, bodies, collisions (pairs and walls), exchange deposition, feed and exit, the
// re-sorting by cell, the solids field and its packing correction, the OU dispersion, the gas
// step and the statistics' sampling (orientation, pressure drop, z90) — on 1 and 2 threads. The
// warm-up makes what is made once (the OpenMP team, the collider's and the deposition's workspaces,
// the first high-water marks); then whole gas cycles are counted. The run is deterministic, so the
// count is too (same seed, same steps, same thread count). The counters are
// tests/allocation_counter.hpp's (operator new, and malloc on glibc).
#include "allocation_counter.hpp"
#include "threads_support.hpp"

#include <matchstick/coupling/riser.hpp>

#include <catch2/catch.hpp>

using namespace matchstick;
using namespace matchstick::coupling;

TEST_CASE("a warmed-up riser step allocates nothing, on 1 and 2 threads", "[riser_allocation]") {
  threads_test::ThreadsGuard guard;
  for (const int T : {1, 2}) {
    CAPTURE(T);
    threads_test::set_threads(T);
    RiserConfig c; // the paper's case, the sound model (packing, dispersion, particle voidage on)
    c.particles = 3000;
    c.write_every = 0;
    c.quiet = true;
    c.threads = T;
    c.stats_from = 0.1; // statistics sampled every 10 steps within the counted steps too
    c.stats_every = 0.01;
    Riser<SoundModel> r(c);
    r.initialise();
    for (int s = 0; s < 150; ++s) r.step(); // the bed forms; every workspace reaches its size
    const std::uint64_t collisions = r.counters().particle_collisions;
    const allocation_counter::Allocations a = allocation_counter::count_allocations([&] {
      for (int s = 0; s < 50; ++s) r.step(); // five gas steps
    });
    CHECK(a.news == 0);
    CHECK(a.mallocs == 0);
    CHECK(r.counters().particle_collisions > collisions); // the collider did work meanwhile
    CHECK(r.orientation().instants() == 11); // steps 100, 110, …, 200: 160–200 counted
  }
}
