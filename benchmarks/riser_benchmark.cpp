// riser_benchmark — the whole coupled riser (coupling/riser.hpp) timed as the driver runs it:
// the paper's case (sound model, 5000 RT 8 cylinders, 5 m/s, 5 × 5 × 30 cells, Δt = 1 ms, gas
// every 10 steps) for 1 s of physical time after a warm-up, a particle-count series and the
// 10 × 10 × 60 grid. Prints a table and writes benchmark.json (issue 7). Build Release.
//
//   riser_benchmark [--quick] [--threads N] [--cases a,b,...] [--time T] [--warmup W]
//                   [--series-time T] [--json FILE] [--no-fork]
//
// Figures per case (benchmarks/README.md explains them):
//   wall_per_sim_s          wall seconds per simulated second over the measured window
//   particle_steps_per_s    Σ_steps (particles in the riser) / wall seconds
//   ns_per_particle_step    the inverse, in ns (the figure that must stay flat in N)
//   phases                  share of each phase of the measured wall time (riser.hpp's
//                           PhaseTimes; "output" = a VTK frame of particles and gas every 0.1 s,
//                           built and written to a scratch directory as the driver does)
//   peak_rss_kb             getrusage ru_maxrss of the process that ran the case at the end of
//                           the measured window (each case runs in its own forked process, so
//                           the peak is the case's own); rss_after_warmup_kb the same after the
//                           warm-up, rss_after_state_hash_kb after the final state hash (which
//                           serialises the whole state)
//   bytes_per_particle      (peak RSS − RSS before the case was built) / N
//   state_hash              Riser::state_hash() at the end: equal for any thread count
//
// Cases (names for --cases):
//   paper      the paper's case as above, measured for --time (1 s) after --warmup (0.1 s)
//   dilute     the same with the four dense-phase switches off (packing, dispersion,
//              particle-voidage, pressure-force): the dilute model the dense phase is weighed
//              against (issue 12's budget: paper within 1.3× of it). Run side by side with
//              paper (--cases paper,dilute), the table ends with their ratio.
//   parcel2    the paper's case as 2500 parcels of W = 2 (--parcel-weight; README "Parcels"):
//              the same real inventory at half the simulated cylinders; measured like paper.
//   n1000, n5000, n20000, n100000
//              the cost-versus-N series at the paper's loading: the riser's cross-section grows
//              with N (Lx = Ly = 0.5 √(N/5000) m, cells of ≈ 100 mm, height 3 m), so particles
//              per cell and per unit volume stay those of the paper's case and only N changes.
//              (N = 100000 in the paper's own 0.5 × 0.5 m riser is refused by the driver's
//              validation at Δt = 1 ms: the estimated collision probability P_i exceeds 1.)
//              Measured for --series-time (0.2 s) after 0.05 s.
//   grid10     5000 cylinders on 10 × 10 × 60 cells (50 mm). The driver's advection limit
//              (u_max Δt ≤ ¼ cell) needs Δt ≤ 0.625 ms there: Δt = 0.5 ms, gas every 20 steps
//              (the same 10 ms gas step). Measured for --time after --warmup.
// --quick: paper for 0.1 s after 0.02 s, n1000/n5000/n20000 for 0.03 s, grid10 for 0.05 s.
#include <matchstick/coupling/riser.hpp>
#include <matchstick/io/atomic_file.hpp>
#include <matchstick/io/riser_output.hpp>

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace matchstick;
using namespace matchstick::coupling;
using Clock = std::chrono::steady_clock;

namespace {

struct Case {
  std::string name;
  RiserConfig cfg;
  double warmup = 0.1;  ///< simulated seconds before the measurement [s]
  double measure = 1.0; ///< simulated seconds measured [s]
};

struct Options {
  bool quick = false;
  bool fork = true;
  int threads = 0; ///< 0: OpenMP's default (OMP_NUM_THREADS, else the cores)
  double time = 1.0, warmup = 0.1, series_time = 0.2, series_warmup = 0.05;
  std::vector<std::string> cases;
  std::string json = "benchmark.json";
};

/// The paper's case (RiserConfig's defaults are Tables 1–2 with the sound model).
RiserConfig paper_case() {
  RiserConfig c;
  c.model = ModelKind::sound;
  c.write_every = 0;
  c.quiet = true;
  return c;
}

/// N cylinders at the paper's loading: cross-section scaled with N, ≈ 100 mm cells.
RiserConfig series_case(long N) {
  RiserConfig c = paper_case();
  c.particles = N;
  const double side = 0.5 * std::sqrt(static_cast<double>(N) / 5000.0);
  const long cells = std::max(1L, std::lround(side / 0.1));
  c.riser = {side, side, 3.0};
  c.grid = {cells, cells, 30};
  return c;
}

std::vector<Case> all_cases(const Options& o) {
  std::vector<Case> v;
  const double t = o.quick ? 0.1 : o.time, w = o.quick ? 0.02 : o.warmup;
  const double st = o.quick ? 0.03 : o.series_time, sw = o.quick ? 0.02 : o.series_warmup;
  v.push_back({"paper", paper_case(), w, t});
  RiserConfig d = paper_case();
  d.packing = d.dispersion = d.particle_voidage = d.pressure_force = false;
  v.push_back({"dilute", d, w, t});
  RiserConfig pw = paper_case(); // the same 5000 real cylinders as 2500 parcels of W = 2
  pw.particles = 2500;
  pw.parcel_weight = 2.0;
  v.push_back({"parcel2", pw, w, t});
  for (long N : {1000L, 5000L, 20000L, 100000L}) {
    if (o.quick && N > 20000) continue;
    v.push_back({"n" + std::to_string(N), series_case(N), sw, st});
  }
  RiserConfig g = paper_case();
  g.grid = {10, 10, 60};
  g.dt = 5e-4;
  g.gas_every = 20;
  v.push_back({"grid10", g, w, o.quick ? 0.05 : t});
  return v;
}

long rss_kb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss; // KB on Linux
}

/// The compiler and the code-generation flags visible to the preprocessor (the build's flags
/// are not passed to the program; these are the ones that matter for speed).
std::string compiler() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("gcc ") + __VERSION__;
#else
  return "unknown";
#endif
}
std::string flags() {
  std::string f;
#if defined(__OPTIMIZE__)
  f += "optimised";
#else
  f += "-O0";
#endif
#if defined(NDEBUG)
  f += " -DNDEBUG (Release)";
#else
  f += " assertions on (not Release)";
#endif
#if defined(_OPENMP)
  f += " -fopenmp(" + std::to_string(_OPENMP) + ")";
#endif
#if defined(__AVX512F__)
  f += " avx512f";
#elif defined(__AVX2__)
  f += " avx2";
#elif defined(__AVX__)
  f += " avx";
#else
  f += " sse2 (no -march)";
#endif
#if defined(__FMA__)
  f += " fma";
#endif
#if defined(__FAST_MATH__)
  f += " -ffast-math";
#endif
  return f;
}

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) {
      const auto p = line.find(':');
      return p == std::string::npos ? line : line.substr(p + 2);
    }
  return "unknown";
}

std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{:.6g}", v);
}

/// Runs one case in this process; returns its JSON object.
template <class Model> std::string run_case(const Case& k, int threads) {
#if defined(_OPENMP)
  if (threads > 0) omp_set_num_threads(threads);
  const int used = omp_get_max_threads();
#else
  const int used = 1;
#endif
  RiserConfig cfg = k.cfg;
  cfg.threads = used;
  cfg.end_time = k.warmup + k.measure;
  validate(cfg);
  const long rss0 = rss_kb();
  const fs::path scratch = fs::temp_directory_path() / fmt::format("matchstick_riser_benchmark_{}",
                                                                   static_cast<long>(getpid()));
  io::ensure_directory(scratch);

  Riser<Model> r(cfg);
  const auto t_init = Clock::now();
  r.initialise();
  const std::int64_t warm_steps = r.steps_for(k.warmup);
  while (r.counters().step < warm_steps) r.step();
  const double init_wall = std::chrono::duration<double>(Clock::now() - t_init).count();
  const long rss_warm = rss_kb(); // the high-water mark so far: built, initialised, warmed up

  const PhaseTimes t0 = r.times();
  const RiserCounters c0 = r.counters();
  const std::int64_t end_steps = warm_steps + r.steps_for(k.measure);
  const std::int64_t write_steps = r.steps_for(0.1);
  double output_s = 0.0, particle_steps = 0.0;
  const auto start = Clock::now();
  while (r.counters().step < end_steps) {
    r.step();
    particle_steps += static_cast<double>(r.particles().size());
    if (r.counters().step % write_steps == 0) {
      const auto o0 = Clock::now();
      io::write_file_atomically(scratch / "particles.vtp", [&](std::ostream& o) {
        io::write_particles_vtp(o, r.particles());
      });
      if (r.gas_solver())
        io::write_file_atomically(scratch / "gas.vtr",
                                  [&](std::ostream& o) { io::write_gas_vtr(o, *r.gas_solver()); });
      output_s += std::chrono::duration<double>(Clock::now() - o0).count();
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const long rss1 = rss_kb();
  const std::uint64_t hash = r.state_hash();
  const long rss_hash = rss_kb();
  fs::remove_all(scratch);

  const double sim = r.time() - static_cast<double>(warm_steps) * cfg.dt;
  std::array<double, PhaseTimes::count + 1> ph{};
  for (int i = 0; i < PhaseTimes::count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    ph[u] = r.times().seconds[u] - t0.seconds[u];
  }
  ph[PhaseTimes::count] = output_s;
  double timed = 0;
  for (double v : ph) timed += v;

  std::string j = "{";
  j += fmt::format("\"name\": \"{}\", \"particles\": {}, \"grid\": [{}, {}, {}], ", k.name,
                   cfg.particles, cfg.grid[0], cfg.grid[1], cfg.grid[2]);
  j += fmt::format("\"riser_m\": [{}, {}, {}], \"dt_s\": {}, \"gas_every\": {}, ",
                   jnum(cfg.riser[0]), jnum(cfg.riser[1]), jnum(cfg.riser[2]), jnum(cfg.dt),
                   cfg.gas_every);
  j += fmt::format("\"model\": \"{}\", \"threads\": {}, ", name_of(cfg.model), used);
  j +=
      fmt::format("\"warmup_sim_s\": {}, \"warmup_wall_s\": {}, ", jnum(k.warmup), jnum(init_wall));
  j += fmt::format("\"sim_s\": {}, \"wall_s\": {}, \"wall_per_sim_s\": {}, ", jnum(sim), jnum(wall),
                   jnum(wall / sim));
  j += fmt::format("\"particle_steps_per_s\": {}, \"ns_per_particle_step\": {}, ",
                   jnum(particle_steps / wall), jnum(1e9 * wall / particle_steps));
  j += "\"phases\": {";
  for (int i = 0; i <= PhaseTimes::count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const char* name = i < PhaseTimes::count ? PhaseTimes::names[u] : "output";
    j += fmt::format("{}\"{}\": {{\"s\": {}, \"share\": {}}}", i ? ", " : "", name, jnum(ph[u]),
                     jnum(wall > 0 ? ph[u] / wall : 0.0));
  }
  j += fmt::format("}}, \"untimed_share\": {}, ", jnum(wall > 0 ? 1.0 - timed / wall : 0.0));
  j += fmt::format("\"particle_collisions\": {}, \"wall_collisions\": {}, \"exited\": {}, ",
                   r.counters().particle_collisions - c0.particle_collisions,
                   r.counters().wall_collisions - c0.wall_collisions,
                   r.counters().exited - c0.exited);
  j += fmt::format(
      "\"peak_rss_kb\": {}, \"rss_before_kb\": {}, \"bytes_per_particle\": {}, ", rss1, rss0,
      jnum(1024.0 * static_cast<double>(rss1 - rss0) / static_cast<double>(cfg.particles)));
  j += fmt::format("\"rss_after_warmup_kb\": {}, \"rss_after_state_hash_kb\": {}, ", rss_warm,
                   rss_hash);
  j += fmt::format("\"state_hash\": \"{:016x}\"}}", hash);
  return j;
}

std::string run_in_process(const Case& k, int threads) {
  if (k.cfg.model == ModelKind::paper) return run_case<PaperModel>(k, threads);
  return run_case<SoundModel>(k, threads);
}

/// Runs the case in a child process (its own peak RSS); the JSON comes back through a pipe.
std::string run_forked(const Case& k, int threads) {
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fd[0]);
    int rc = 0;
    try {
      const std::string j = run_in_process(k, threads);
      std::size_t off = 0;
      while (off < j.size()) {
        const ssize_t w = write(fd[1], j.data() + off, j.size() - off);
        if (w <= 0) break;
        off += static_cast<std::size_t>(w);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "riser_benchmark: %s: %s\n", k.name.c_str(), e.what());
      rc = 1;
    }
    close(fd[1]);
    std::fflush(stderr);
    _exit(rc);
  }
  close(fd[1]);
  std::string j;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fd[0], buf, sizeof buf);
    if (n <= 0) break;
    j.append(buf, static_cast<std::size_t>(n));
  }
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || j.empty())
    throw std::runtime_error("case " + k.name + " failed");
  return j;
}

/// A number field of a flat JSON object written by run_case (enough for the table).
double field(const std::string& j, const std::string& key) {
  const auto p = j.find("\"" + key + "\": ");
  if (p == std::string::npos) return NAN;
  return std::strtod(j.c_str() + p + key.size() + 4, nullptr);
}
double phase_share(const std::string& j, const std::string& phase) {
  const auto p = j.find("\"" + phase + "\": {");
  if (p == std::string::npos) return NAN;
  const auto q = j.find("\"share\": ", p);
  return std::strtod(j.c_str() + q + 9, nullptr);
}

[[noreturn]] void usage(const std::string& msg) {
  std::fprintf(
      stderr,
      "riser_benchmark: %s\nusage: riser_benchmark [--quick] [--threads N] "
      "[--cases paper,dilute,parcel2,n1000,n5000,n20000,n100000,grid10] [--time T] [--warmup W] "
      "[--series-time T] [--json FILE] [--no-fork]\n",
      msg.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) usage(std::string(argv[i]) + " needs a value");
    return argv[++i];
  };
  auto positive = [&](const std::string& key, const std::string& v) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (!end || *end || !(x > 0) || x > 1e4)
      usage(key + " = \"" + v + "\" must be a number in (0, 1e4]");
    return x;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick")
      o.quick = true;
    else if (a == "--no-fork")
      o.fork = false;
    else if (a == "--threads") {
      const double t = positive(a, value(i));
      if (t != std::floor(t) || t > 256) usage("--threads must be an integer in [1, 256]");
      o.threads = static_cast<int>(t);
    } else if (a == "--time")
      o.time = positive(a, value(i));
    else if (a == "--warmup")
      o.warmup = positive(a, value(i));
    else if (a == "--series-time")
      o.series_time = positive(a, value(i));
    else if (a == "--json")
      o.json = value(i);
    else if (a == "--cases") {
      std::stringstream ss(value(i));
      std::string c;
      while (std::getline(ss, c, ',')) o.cases.push_back(c);
    } else if (a == "--help" || a == "-h")
      usage("help");
    else
      usage("unknown argument " + a);
  }
  return o;
}

} // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::vector<Case> cases;
  for (const Case& k : all_cases(o)) {
    const bool want =
        o.cases.empty() || std::find(o.cases.begin(), o.cases.end(), k.name) != o.cases.end();
    if (want) cases.push_back(k);
  }
  if (!o.cases.empty() && cases.size() != o.cases.size())
    usage("unknown case among --cases (or n100000 with --quick)");
  // a case the driver would refuse is refused here, before any work
  for (const Case& k : cases) {
    try {
      RiserConfig c = k.cfg;
      c.end_time = k.warmup + k.measure;
      validate(c);
    } catch (const InputError& e) {
      usage("case " + k.name + ": " + e.what());
    }
  }

  std::printf("%-8s %7s %10s %7s %7s %9s %12s %9s %8s  %s\n", "case", "N", "grid", "sim s",
              "wall s", "wall/sim", "p-steps/s", "ns/p-step", "B/part", "phases (share of wall)");
  std::vector<std::string> results;
  for (const Case& k : cases) {
    std::fflush(stdout);
    const std::string j = o.fork ? run_forked(k, o.threads) : run_in_process(k, o.threads);
    results.push_back(j);
    std::string ph;
    for (int i = 0; i <= PhaseTimes::count; ++i) {
      const char* name =
          i < PhaseTimes::count ? PhaseTimes::names[static_cast<std::size_t>(i)] : "output";
      const double s = phase_share(j, name);
      if (s >= 0.005) ph += fmt::format("{} {:.0f}%, ", name, 100 * s);
    }
    std::printf("%-8s %7.0f %10s %7.3f %7.2f %9.2f %12.3g %9.0f %8.0f  %s\n", k.name.c_str(),
                field(j, "particles"),
                fmt::format("{}x{}x{}", k.cfg.grid[0], k.cfg.grid[1], k.cfg.grid[2]).c_str(),
                field(j, "sim_s"), field(j, "wall_s"), field(j, "wall_per_sim_s"),
                field(j, "particle_steps_per_s"), field(j, "ns_per_particle_step"),
                field(j, "bytes_per_particle"), ph.c_str());
  }
  // the dense phase's cost: paper over dilute, when both ran
  double paper_w = 0.0, dilute_w = 0.0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (cases[i].name == "paper") paper_w = field(results[i], "wall_per_sim_s");
    if (cases[i].name == "dilute") dilute_w = field(results[i], "wall_per_sim_s");
  }
  if (paper_w > 0.0 && dilute_w > 0.0)
    std::printf("dense phase: paper / dilute = %.3f (wall per simulated s)\n", paper_w / dilute_w);
  std::string json = "{\n";
  json += fmt::format("  \"machine\": {{\"nproc\": {}, \"cpu\": \"{}\"}},\n",
                      sysconf(_SC_NPROCESSORS_ONLN), cpu_model());
  json += fmt::format("  \"compiler\": \"{}\",\n  \"flags\": \"{}\",\n", compiler(), flags());
  json += fmt::format("  \"quick\": {},\n  \"cases\": [\n", o.quick ? "true" : "false");
  for (std::size_t i = 0; i < results.size(); ++i)
    json += "    " + results[i] + (i + 1 < results.size() ? ",\n" : "\n");
  json += "  ]\n}\n";
  io::write_file_atomically(o.json, json);
  std::printf("compiler %s; %s\nwritten %s\n", compiler().c_str(), flags().c_str(), o.json.c_str());
  return 0;
}
