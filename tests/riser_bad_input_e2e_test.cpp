// Bad input to the `riser` program stops before any work: exit status 2, a message naming the
// key and the value (and the allowed range where there is one), and no output directory (neither
// DIR nor DIR.partial).
#include "process_support.hpp"
#include "riser_test_support.hpp"

#include <catch2/catch.hpp>

using namespace riser_test;

namespace {
struct Case {
  const char* args;
  const char* must_mention; // key (and value) the message must name
};

void expect_rejected(const std::string& args, const std::string& mention, const std::string& tag) {
  const fs::path dir = scratch("bad_" + tag);
  const auto r = run_riser(args + " --quiet --output " + dir.string(), "bad_" + tag);
  INFO("riser " << args << "\nstderr: " << r.err);
  CHECK(r.status == 2);
  CHECK(r.err.find(mention) != std::string::npos);
  CHECK(r.out.empty());
  CHECK_FALSE(fs::exists(dir));
  CHECK_FALSE(fs::exists(dir.string() + ".partial"));
}
} // namespace

TEST_CASE("bad values on the command line") {
  const std::vector<Case> cases{
      {"--dt 1", "dt = 1 s is outside the allowed range"}, // crosses cells, P_i >= 1, gas CFL
      {"--dt 0", "dt = 0 s is outside the allowed range"},
      {"--dt -0.001", "dt = -0.001"},
      {"--dt 0.003", "dt = 0.003"}, // a quarter cell per step exceeded
      {"--diameter 0", "diameter = 0 m is outside the allowed range (0"},
      {"--diameter -0.004", "diameter = -0.004"},
      {"--density 0", "density = 0 kg/m^3"},
      {"--density -600", "density = -600"},
      {"--slenderness 0", "slenderness = 0"},
      {"--particles 0", "particles = 0"},
      {"--particles -5", "particles = -5"},
      {"--parcel-weight 0.5", "parcel-weight = 0.5 is outside the allowed range [1, 1000000]"},
      {"--parcel-weight 2e6", "parcel-weight = 2000000 is outside the allowed range"},
      {"--parcel-weight two", "parcel-weight = \"two\""},
      {"--particles 20000 --parcel-weight 2", "collision probability"}, // real n = N W (20000 runs)
      {"--end-time 0", "end-time = 0 s"},
      {"--end-time -1", "end-time = -1 s"},
      {"--inlet-velocity 0", "inlet-velocity = 0 m/s"},
      {"--grid 0,5,30", "grid.nx = 0"},
      {"--grid 5,5,200", "grid.nz = 200 is outside the allowed range [1, 93]"}, // cells < L
      {"--grid 5,5", "grid = \"5,5\" must be three"},
      {"--gas-every 0", "gas-every = 0"},
      {"--gas-every 100", "gas step dt*gas-every = 0.1 s"}, // gas Courant number
      {"--particles 100000", "collision probability"},      // P_i >= 1 at this loading
      {"--model best", "model = \"best\" is not one of: paper, sound"},
      {"--drag stokes", "drag = \"stokes\" is not one of"},
      {"--impulse hard", "impulse = \"hard\""},
      {"--cross-section big", "cross-section = \"big\""},
      {"--orientation random", "orientation = \"random\""},
      {"--pitching-torque maybe", "pitching-torque = \"maybe\""},
      {"--near-wall wall", "near-wall = \"wall\" is not one of: log-law, cell"},
      {"--pitching-torque-scale 11", "pitching-torque-scale = 11 is outside the allowed range"},
      {"--pitching-torque-scale -1", "pitching-torque-scale = -1 is outside the allowed range"},
      {"--inlet-jet-excess 0.6", "inlet-jet-excess = 0.6 is outside the allowed range [0, 0.5625]"},
      {"--inlet-jet-excess -0.1", "inlet-jet-excess = -0.1"},
      {"--inlet-jet-area 1", "inlet-jet-area = 1 is outside the allowed range"},
      {"--inlet-jet-area 0.9 --inlet-jet-excess 0.1",
       "inlet-jet-excess = 0.1 is outside the allowed range [0, 0]"},
      {"--distributor-loss -1", "distributor-loss = -1 is outside the allowed range [0, 10000]"},
      {"--distributor-loss 1e5", "distributor-loss = 100000 is outside the allowed range"},
      {"--distributor-loss 1 --inlet-jet-excess 0.2",
       "distributor-loss = 1 with inlet-jet-excess = 0.2"},
      {"--lift-scale 11", "lift-scale = 11 is outside the allowed range"},
      {"--lift-scale -1", "lift-scale = -1 is outside the allowed range"},
      {"--end-time abc", "end-time = \"abc\" is not a number"},
      {"--particles 1.5", "particles = \"1.5\" is not an integer"},
      {"--threads 0", "threads = 0"},
      {"--seed -1", "seed = -1"},
      {"--stats-every 0", "stats-every = 0"},
      {"--write-every -1", "write-every = -1"},
      {"--restitution 1.5", "restitution = 1.5"},
      {"--bogus 3", "--bogus"},
      {"--sweep slenderness", "sweep = \"slenderness\" must be KEY=V1,V2"},
      {"--sweep slenderness=6,0", "slenderness = 0"}, // every sweep value checked first
      {"--sweep colour=1,2", "sweep key \"colour\""},
      {"--restart /nonexistent/checkpoint.bin", "restart = \"/nonexistent/checkpoint.bin\""},
      {"--restart /dev/null", "restart = \"/dev/null\": the file is empty"},
      // issue 17: inputs that hung or diverged
      {"--density 1.205", "density = 1.205 kg/m^3 is outside the allowed range (1.205, 100000]"},
      {"--density 2", "dt = 0.001 s (particle response time"},     // light: drag explicit unstable
      {"--diameter 1e-5", "dt = 0.001 s (particle response time"}, // small, likewise
      {"--inlet-velocity 1e-300", "inlet-velocity = 1e-300 m/s is outside the allowed range "
                                  "[0.06909543568, 50] m/s"},
      {"--inlet-velocity 0.05", "inlet-velocity = 0.05 m/s"}, // laminar: Re_Dh < 2300
      {"--dt 1e-300", "dt = 1e-300 s is outside the allowed range [1e-06, 1] s"},
      {"--dt 1e-5 --end-time 1e5", "dt = 1e-05 s (at most 1e9 particle steps"},
      {"--write-every 1e300", "write-every = 1e+300 s is outside the allowed range [0, 100000]"},
      {"--checkpoint-every 1e300", "checkpoint-every = 1e+300 s"},
      {"--stats-every 1e300", "stats-every = 1e+300 s"},
  };
  int n = 0;
  for (const auto& c : cases) expect_rejected(c.args, c.must_mention, "cli" + std::to_string(n++));
}

TEST_CASE("bad case files: unknown key, wrong type, bad value, syntax") {
  const fs::path base = fs::path(MATCHSTICK_BINARY_DIR) / "tests" / "riser_e2e_out";
  fs::create_directories(base);
  const std::vector<std::pair<std::string, std::string>> files{
      {"colour = \"red\"\n", "unknown key \"colour\""},
      {"particles = \"many\"\n", "key \"particles\" must be an integer"},
      {"dt = \"fast\"\n", "key \"dt\" must be a number"},
      {"grid = [5, 5]\n", "key \"grid\" must be an array of three"},
      {"grid = [5, 5, 3.5]\n", "key \"grid\" must be an array of three integers"},
      {"model = 3\n", "key \"model\" must be a string"},
      {"near-wall = \"log\"\n", "near-wall = \"log\" is not one of: log-law, cell"},
      {"density = -1.0\n", "density = -1 kg/m^3"},
      {"dt = 1.0\n", "dt = 1 s"},
      {"particles = \n", "case file"},
  };
  int n = 0;
  for (const auto& [text, mention] : files) {
    const fs::path f = base / ("bad_case_" + std::to_string(n) + ".toml");
    {
      std::ofstream o(f);
      o << text;
    }
    expect_rejected(f.string(), mention, "toml" + std::to_string(n++));
  }
  expect_rejected((base / "no_such_case.toml").string(), "does not exist", "toml_missing");
}

TEST_CASE("a restart from another case's checkpoint is refused without writing anything") {
  const fs::path a = scratch("bad_restart_src");
  REQUIRE(run_riser("--end-time 0.02 --particles 50 --checkpoint-every 0.01 --quiet --output " +
                        a.string(),
                    "bad_restart_src")
              .status == 0);
  expect_rejected("--end-time 0.04 --particles 60 --restart " + (a / "checkpoint.bin").string(),
                  "different case", "restart_other");
  // the gas seen near the walls is part of the case (the default is cell)
  expect_rejected("--end-time 0.04 --particles 50 --near-wall log-law --restart " +
                      (a / "checkpoint.bin").string(),
                  "different case", "restart_near_wall");
}

TEST_CASE("the command line wins over a bad value in the case file") {
  const fs::path base = fs::path(MATCHSTICK_BINARY_DIR) / "tests" / "riser_e2e_out";
  const fs::path f = base / "overridden.toml";
  {
    std::ofstream o(f);
    o << "dt = 1.0\nend-time = 0.01\nparticles = 20\n";
  }
  const fs::path dir = scratch("overridden");
  const auto r =
      run_riser(f.string() + " --dt 0.001 --quiet --output " + dir.string(), "overridden");
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(fs::exists(dir / "summary.json"));
}

TEST_CASE("a density at or below the gas's is refused at once, not a hang (issue 17)") {
  // before: NanbuCollider::process_cell sub-cycled without bound after the explicit drag blew up
  for (const char* rho : {"0.001", "1e-300", "1.2"}) {
    const fs::path dir = scratch(std::string("bad_density_") + rho);
    const fs::path base = dir.parent_path();
    const auto end = process_test::wait_for(
        process_test::spawn({riser_binary(), "--density", rho, "--quiet", "--output", dir.string()},
                            (base / "bad_density.stdout").string(),
                            (base / "bad_density.stderr").string()),
        20);
    const std::string err = slurp(base / "bad_density.stderr");
    INFO("--density " << rho << ": " << err);
    REQUIRE_FALSE(end.timed_out);
    CHECK(end.exited);
    CHECK(end.status == 2);
    CHECK(end.seconds < 5);
    CHECK(err.find(std::string("density = ") + rho) != std::string::npos);
    CHECK(err.find("outside the allowed range (1.205, 100000] kg/m^3") != std::string::npos);
    CHECK_FALSE(fs::exists(dir));
    CHECK_FALSE(fs::exists(dir.string() + ".partial"));
  }
}
