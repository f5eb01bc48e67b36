// End-to-end: the `riser` program. A short run (300 cylinders, 0.2 s) of each model writes every
// file, each parses, the orientation fractions of each group sum to 1, the VTK files are
// well-formed XML whose arrays hold the declared number of values; the same seed gives the same
// summary on 1 and 2 threads; an interrupted-and-restarted run ends in the same state; the TOML
// case file is read and the command line wins; a sweep writes its table.
#include "riser_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <set>

using namespace riser_test;

namespace {

const std::set<std::string> groups{
    "all",   "up",    "A1",    "A2",    "A3",         "A4",         "A5",    "A6",    "R1",
    "R2",    "R3",    "R4",    "R5",    "wall_plane", "front_view", "up_A1", "up_A2", "up_A3",
    "up_A4", "up_A5", "up_A6", "up_R1", "up_R2",      "up_R3",      "up_R4", "up_R5"};

void check_vtp(const fs::path& f) {
  INFO(f.string());
  auto root = parse_xml(slurp(f));
  REQUIRE(root->name == "VTKFile");
  CHECK(root->attr.at("type") == "PolyData");
  CHECK(root->attr.at("header_type") == "UInt64");
  const XmlElement* piece = root->child("PolyData")->child("Piece");
  REQUIRE(piece);
  const std::size_t N = std::stoul(piece->attr.at("NumberOfPoints"));
  CHECK(std::stoul(piece->attr.at("NumberOfVerts")) == N);
  std::map<std::string, int> comps;
  for (const auto& a : piece->child("PointData")->children)
    comps[a->attr.at("Name")] = check_data_array(*a, N);
  CHECK(comps == std::map<std::string, int>{{"axis", 3},
                                            {"velocity", 3},
                                            {"angular_velocity", 3},
                                            {"nutation_deg", 1},
                                            {"length", 1},
                                            {"diameter", 1},
                                            {"id", 1},
                                            {"glyph_scale", 3}});
  CHECK(check_data_array(*piece->child("Points")->child("DataArray"), N) == 3);
  for (const auto& a : piece->child("Verts")->children) check_data_array(*a, N);
}

void check_vtr(const fs::path& f, int nx, int ny, int nz) {
  INFO(f.string());
  auto root = parse_xml(slurp(f));
  REQUIRE(root->name == "VTKFile");
  CHECK(root->attr.at("type") == "RectilinearGrid");
  const XmlElement* grid = root->child("RectilinearGrid");
  CHECK(grid->attr.at("WholeExtent") ==
        "0 " + std::to_string(nx) + " 0 " + std::to_string(ny) + " 0 " + std::to_string(nz));
  const XmlElement* piece = grid->child("Piece");
  const std::size_t cells = static_cast<std::size_t>(nx * ny * nz);
  std::set<std::string> names;
  for (const auto& a : piece->child("CellData")->children) {
    check_data_array(*a, cells);
    names.insert(a->attr.at("Name"));
  }
  CHECK(names == std::set<std::string>{"velocity", "p", "k", "epsilon", "phi_g", "nut"});
  const auto& co = piece->child("Coordinates")->children;
  REQUIRE(co.size() == 3);
  check_data_array(*co[0], static_cast<std::size_t>(nx + 1));
  check_data_array(*co[1], static_cast<std::size_t>(ny + 1));
  check_data_array(*co[2], static_cast<std::size_t>(nz + 1));
}

std::vector<fs::path> pvd_files(const fs::path& pvd) {
  auto root = parse_xml(slurp(pvd));
  REQUIRE(root->attr.at("type") == "Collection");
  std::vector<fs::path> out;
  for (const auto& d : root->child("Collection")->children)
    out.push_back(pvd.parent_path() / d->attr.at("file"));
  return out;
}

void check_outputs(const fs::path& dir, long particles) {
  REQUIRE(fs::is_directory(dir));
  CHECK_FALSE(fs::exists(dir.string() + ".partial"));
  for (const char* f : {"summary.json", "orientation.csv", "orientation_series.csv",
                        "exit_time.csv", "gas_profiles.csv", "particles.pvd", "gas.pvd"})
    CHECK(fs::exists(dir / f));
  // summary.json
  const Json s = parse_json(slurp(dir / "summary.json"));
  for (const char* k :
       {"model", "parameters", "simulated_time_s", "wall_time_s", "particle_steps", "gas_steps",
        "particles_in_riser", "particles_exited", "collisions", "mean_folded_nutation_deg",
        "pressure_drop_Pa", "solids_holdup", "state_hash"})
    CHECK(s.has(k));
  CHECK(s["simulated_time_s"].num == Approx(0.2));
  CHECK(s["particle_steps"].num == 200);
  CHECK(s["gas_steps"].num == 20);
  CHECK(s["particles_in_riser"].num == particles); // circulating: the inventory stays N
  CHECK(s["collisions"].has("particle"));
  CHECK(s["collisions"].has("wall"));
  CHECK(s["parameters"]["particles"].num == particles);
  const double theta = s["mean_folded_nutation_deg"].num;
  CHECK(theta >= 0.0);
  CHECK(theta <= 90.0);
  // orientation.csv
  const Csv o = parse_csv(slurp(dir / "orientation.csv"));
  CHECK(o.header ==
        std::vector<std::string>{"group", "theta_lo_deg", "theta_hi_deg", "fraction", "samples"});
  std::map<std::string, std::vector<double>> frac;
  for (const auto& r : o.rows) {
    CHECK(number(r[2]) - number(r[1]) == Approx(15.0));
    frac[r[0]].push_back(number(r[3]));
    // a group's fractions are nan exactly when it has 0 samples
    CHECK(std::isnan(number(r[3])) == (number(r[4]) == 0.0));
  }
  // the `all` group samples every cylinder at every instant of the window
  for (const auto& r : o.rows)
    if (r[0] == "all")
      CHECK(number(r[4]) == Approx(s["statistics_samples"].num * s["particles_in_riser"].num));
  std::set<std::string> seen;
  for (const auto& [g, f] : frac) {
    INFO("group " << g);
    seen.insert(g);
    CHECK(f.size() == 6);
    if (std::isnan(f[0])) continue; // a group never sampled (e.g. no cylinder that high yet)
    double sum = 0;
    for (double v : f) {
      CHECK(v >= 0.0);
      sum += v;
    }
    CHECK(sum == Approx(1.0).epsilon(1e-12));
  }
  CHECK(seen == groups);
  CHECK_FALSE(std::isnan(frac["all"][0]));
  // orientation_series.csv: every instant's raw counts; summed over the instants they are the
  // pooled counts (fraction × samples) of orientation.csv, and `all` counts every cylinder
  const Csv os = parse_csv(slurp(dir / "orientation_series.csv"));
  CHECK(os.header ==
        std::vector<std::string>{"time_s", "group", "theta_lo_deg", "theta_hi_deg", "count"});
  std::map<std::pair<std::string, std::string>, double> pooled;
  std::map<std::string, double> all_at;
  std::set<double> times;
  for (const auto& r : os.rows) {
    pooled[{r[1], r[2]}] += number(r[4]);
    if (r[1] == "all") all_at[r[0]] += number(r[4]);
    times.insert(number(r[0]));
  }
  CHECK(static_cast<double>(times.size()) == s["statistics_samples"].num);
  CHECK(os.rows.size() == times.size() * groups.size() * 6);
  for (const auto& [t, n] : all_at) CHECK(n == s["particles_in_riser"].num);
  for (const auto& r : o.rows) {
    INFO("group " << r[0] << " bin " << r[1]);
    if (number(r[4]) == 0.0) {
      CHECK(pooled[{r[0], r[1]}] == 0.0);
      continue;
    }
    CHECK(pooled[{r[0], r[1]}] == Approx(number(r[3]) * number(r[4])).epsilon(1e-9));
  }
  // exit_time.csv
  const Csv e = parse_csv(slurp(dir / "exit_time.csv"));
  CHECK(e.header ==
        std::vector<std::string>{"region", "count", "mean_time_s", "ratio", "std_time_s"});
  CHECK(e.rows.size() == 6);
  for (const auto& r : e.rows) {
    number(r[1]);
    number(r[2]);
    number(r[3]);
    const double sd = number(r[4]); // nan exactly below two exits
    CHECK(std::isnan(sd) == (number(r[1]) < 2.0));
    if (!std::isnan(sd)) CHECK(sd >= 0.0);
  }
  // gas_profiles.csv
  const Csv g = parse_csv(slurp(dir / "gas_profiles.csv"));
  CHECK(g.header == std::vector<std::string>{"line", "x", "y", "z", "ux", "uy", "uz", "k",
                                             "epsilon", "p", "phi_g"});
  CHECK(g.rows.size() == 30 + 3 * 5);
  for (const auto& r : g.rows) {
    const double phi = number(r[g.col("phi_g")]);
    CHECK(phi > 0.0);
    CHECK(phi <= 1.0);
  }
  // ParaView files
  const auto pf = pvd_files(dir / "particles.pvd");
  const auto gf = pvd_files(dir / "gas.pvd");
  CHECK(pf.size() == 3); // t = 0, 0.1, 0.2
  CHECK(gf.size() == 3);
  for (const auto& f : pf) check_vtp(f);
  for (const auto& f : gf) check_vtr(f, 5, 5, 30);
}

std::string without_wall_time(std::string s) {
  // drop the lines that depend on the machine: wall time and its ratio, threads
  std::string out;
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line))
    if (line.find("wall_time_s") == std::string::npos &&
        line.find("wall_seconds") == std::string::npos &&
        line.find("\"threads\"") == std::string::npos)
      out += line + "\n";
  return out;
}

} // namespace

TEST_CASE("each model writes every file, and each parses") {
  for (const char* model : {"sound", "paper"}) {
    INFO("model " << model);
    const fs::path dir = scratch(std::string("model_") + model);
    const auto r =
        run_riser("--model " + std::string(model) +
                      " --end-time 0.2 --particles 300 --write-every 0.1 --output " + dir.string(),
                  std::string("model_") + model);
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK(r.err.empty());
    CHECK(r.out.find("phase timing") != std::string::npos); // the timing table
    check_outputs(dir, 300);
    const Json s = parse_json(slurp(dir / "summary.json"));
    CHECK(s["model"].str == model);
    // the gas seen near the side walls: the wall function's profile in sound, trilinear in paper
    CHECK(s["choices"]["near_wall"].str == "cell"); // both models (riser_config.hpp)
    // the exchange conserves momentum: the gas receives minus what the elements receive, plus,
    // with the semi-implicit drag (sound), the lag the summary reports, small against it
    const double g = s["momentum_exchange_Ns"]["gas_z"].num;
    const double e = s["momentum_exchange_Ns"]["elements_z"].num;
    const double lag = s["momentum_exchange_Ns"]["implicit_drag_lag_z"].num;
    CHECK(e > 0.0);
    CHECK(lag == g + e);
    if (std::string(model) == "paper")
      CHECK(std::abs(g + e) <= 1e-12 * std::abs(e));
    else
      CHECK(std::abs(lag) < 0.01 * std::abs(e));
  }
}

TEST_CASE("--quiet prints nothing; same seed gives the same summary on 1 and 2 threads") {
  const fs::path a = scratch("det_a"), b = scratch("det_b"), c = scratch("det_c");
  const std::string common = " --end-time 0.1 --particles 200 --seed 5 --quiet --output ";
  const auto ra = run_riser(common + a.string(), "det_a");
  const auto rb = run_riser(common + b.string(), "det_b");
  const auto rc = run_riser(common + c.string() + " --threads 2", "det_c");
  REQUIRE(ra.status == 0);
  REQUIRE(rb.status == 0);
  REQUIRE(rc.status == 0);
  CHECK(ra.out.empty());
  CHECK(ra.err.empty());
  const std::string sa = without_wall_time(slurp(a / "summary.json"));
  CHECK(sa == without_wall_time(slurp(b / "summary.json")));
  CHECK(sa == without_wall_time(slurp(c / "summary.json")));
  CHECK(slurp(a / "orientation.csv") == slurp(c / "orientation.csv"));
}

TEST_CASE("a run interrupted at a checkpoint and restarted ends bit-for-bit as one that was not") {
  const fs::path a = scratch("ck_a"), b = scratch("ck_b"), c = scratch("ck_c");
  const std::string common = " --particles 200 --stats-from 0.05 --stats-every 0.01 --quiet ";
  REQUIRE(
      run_riser(common + "--end-time 0.1 --checkpoint-every 0.05 --output " + a.string(), "ck_a")
          .status == 0);
  REQUIRE(fs::exists(a / "checkpoint.bin"));
  const auto rb = run_riser(common + "--end-time 0.2 --restart " + (a / "checkpoint.bin").string() +
                                " --output " + b.string(),
                            "ck_b");
  INFO(rb.err);
  REQUIRE(rb.status == 0);
  REQUIRE(run_riser(common + "--end-time 0.2 --output " + c.string(), "ck_c").status == 0);
  const Json jb = parse_json(slurp(b / "summary.json")), jc = parse_json(slurp(c / "summary.json"));
  CHECK(jb["restarted"].b);
  CHECK(jb["state_hash"].str == jc["state_hash"].str);
  CHECK(jb["particle_steps"].num == jc["particle_steps"].num);
  CHECK(slurp(b / "orientation.csv") == slurp(c / "orientation.csv"));
  CHECK(slurp(b / "orientation_series.csv") == slurp(c / "orientation_series.csv"));
  CHECK(slurp(b / "exit_time.csv") == slurp(c / "exit_time.csv"));
}

TEST_CASE("the TOML case file is read and the command line wins") {
  const fs::path dir = scratch("toml");
  const fs::path toml = dir.parent_path() / "case.toml";
  {
    std::ofstream f(toml);
    f << "# a small case\nparticles = 100\nend-time = 0.05\nslenderness = 6\n"
         "grid = [5, 5, 30]\nmodel = \"paper\"\nquiet = true\nwrite_every = 0.05\n";
  }
  const auto r = run_riser(toml.string() + " --particles 120 --output " + dir.string(), "toml");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Json s = parse_json(slurp(dir / "summary.json"));
  CHECK(s["parameters"]["particles"].num == 120); // command line wins
  CHECK(s["parameters"]["slenderness"].num == 6); // from the file
  CHECK(s["model"].str == "paper");
  CHECK(s["simulated_time_s"].num == Approx(0.05));
}

TEST_CASE("a sweep runs each value into DIR/KEY=V and writes the sweep table") {
  const fs::path dir = scratch("sweep");
  const auto r = run_riser("--sweep slenderness=6,8 --end-time 0.05 --particles 60 --quiet "
                           "--stats-from 0 --output " +
                               dir.string(),
                           "sweep");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(fs::exists(dir / "slenderness=6" / "summary.json"));
  CHECK(fs::exists(dir / "slenderness=8" / "summary.json"));
  CHECK(
      parse_json(slurp(dir / "slenderness=6" / "summary.json"))["parameters"]["slenderness"].num ==
      6);
  const Csv s = parse_csv(slurp(dir / "sweep_orientation.csv"));
  CHECK(s.header == std::vector<std::string>{"value", "theta_lo_deg", "theta_hi_deg", "fraction"});
  CHECK(s.rows.size() == 12);
  // the regime map: one row per value, the bed weight per area of the inventory
  const Csv rg = parse_csv(slurp(dir / "sweep_regime.csv"));
  CHECK(rg.header == std::vector<std::string>{"value", "pressure_drop_Pa", "bed_weight_Pa",
                                              "bed_height_m", "packed_height_m", "solids_holdup",
                                              "exits_per_s", "mean_nutation_deg"});
  REQUIRE(rg.rows.size() == 2);
  CHECK(rg.rows[0][0] == "6");
  for (const auto& row : rg.rows) {
    const double RT = number(row[0]);
    const double m = 600.0 * 0.25 * 3.141592653589793 * 0.004 * 0.004 * (RT * 0.004);
    CHECK(number(row[2]) == Approx(60 * m * 9.81 / 0.25).epsilon(1e-9));
    CHECK(number(row[3]) > 0.0);
    // the pressure drop and the bed height are the case's means over its statistics instants
    const Json bed = parse_json(slurp(dir / ("slenderness=" + row[0]) / "summary.json"))["bed"];
    CHECK(number(row[1]) == Approx(bed["mean_pressure_drop_Pa"].num).epsilon(1e-12));
    CHECK(number(row[3]) == Approx(bed["mean_height_m"].num).epsilon(1e-12));
  }
  for (const char* v : {"6", "8"}) {
    double sum = 0;
    bool any_nan = false;
    for (const auto& row : s.rows)
      if (row[0] == v) {
        const double f = number(row[3]);
        any_nan = any_nan || std::isnan(f);
        sum += f;
      }
    if (!any_nan) CHECK(sum == Approx(1.0).epsilon(1e-12));
  }
}
