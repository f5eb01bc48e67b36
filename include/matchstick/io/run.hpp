// matchstick/io/run.hpp — a riser run as the `riser` program makes it, for any code to drive:
// the case (or each case of its sweep) simulated into DIR.partial/ and renamed to DIR/ at the
// end, with ParaView frames, checkpoints, progress lines, the result files and the phase timing.
//
//   io::run_riser(cfg, choose);   // choose(const RiserConfig&) → a std::variant of model bundles
//
// `choose` is the caller's: it assembles the policies (coupling/models.hpp) and returns the one
// bundle to run, chosen once for a whole simulation (the variant is visited around the loop).
// Order:
//  1. everything that can be checked before any work is checked: validate() (case_keys.hpp), the
//     output target (not a file; an existing directory must be a riser output), every value of
//     the sweep, the restart file (checkpoint_file.hpp: header, length, CRC-32; then the Riser
//     is built and restored from it, so another case's or a damaged state is refused here too);
//     bad input throws InputError and nothing is written;
//  2. DIR.partial/ is made (kept on a restart, so that the frames before it remain);
//  3. the case runs (a sweep `KEY=V1,V2,...`: each value into DIR.partial/KEY=V/, then
//     sweep_orientation.csv `value,theta_lo_deg,theta_hi_deg,fraction` of the `up` group,
//     sweep_regime.csv (riser_output.hpp's CaseResult per value: pressure drop and bed height
//     (90th percentile of z), each the mean over the statistics instants, bed weight per area,
//     packed height, hold-up, exits per second, mean nutation) and sweep_key.txt);
//  4. DIR.partial/ is renamed to DIR/ (a previous DIR replaced).
// An InputError met while running removes DIR.partial/ if this run made it; any other failure
// leaves it and throws RunFailed, whose message names it.
// Stopping: while a case steps (from the end of the initial steady gas solve, or of the restore,
// to its last step), SIGINT and SIGTERM only set a flag (the default action is back for a second
// signal of the same kind, and outside that span); the loop looks at it at each step boundary and
// then writes checkpoint.bin and summary.json ("interrupted": true) into the work directory, leaves
// DIR.partial/ with INTERRUPTED.txt, one line saying how to continue (the whole `riser ...
// --restart DIR.partial/checkpoint.bin --output DIR` command), and throws Interrupted with that
// line (the riser program prints it and exits 128 + the signal's number: 130 for SIGINT, 143 for
// SIGTERM). A run that completes removes INTERRUPTED.txt. One case: frames
// (particles/particles_STEP.vtp, gas/gas_STEP.vtr) every write_every and at the end, the series
// files (.pvd) rewritten after each frame; checkpoint.bin every checkpoint_every
// (checkpoint_file.hpp's format); every file written atomically (atomic_file.hpp); the result
// files of riser_output.hpp at the end. Progress unless quiet: on a terminal one line redrawn at
// most twice a second, otherwise a line every 10 %; then the wall seconds per phase. Threads:
// omp_set_num_threads(cfg.threads).
#pragma once

#include <matchstick/coupling/case_keys.hpp>
#include <matchstick/coupling/riser.hpp>
#include <matchstick/coupling/riser_statistics.hpp>
#include <matchstick/io/atomic_file.hpp>
#include <matchstick/io/checkpoint_file.hpp>
#include <matchstick/io/riser_output.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <variant>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif
#include <signal.h>
#include <unistd.h>

namespace matchstick::io {

/// A run that failed after it started; DIR.partial/ is left for inspection.
struct RunFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A run stopped by SIGINT or SIGTERM at a step boundary: the final checkpoint and summary.json
/// are written and DIR.partial/ is left; what() is the one line saying how to continue.
struct Interrupted : std::runtime_error {
  Interrupted(int sig, const std::string& line) : std::runtime_error(line), signal(sig) {}
  int signal; ///< SIGINT or SIGTERM
  /// The exit status a program reports: 128 + the signal's number (the shell's convention).
  int exit_status() const noexcept { return 128 + signal; }
};

namespace detail {

namespace fs = std::filesystem;
using Frames = std::vector<std::pair<double, std::string>>;

/// The progress line: on a terminal redrawn at most twice a second, otherwise printed each 10 %.
class Progress {
public:
  using Clock = std::chrono::steady_clock;
  explicit Progress(bool quiet)
      : quiet_(quiet), tty_(isatty(fileno(stdout)) != 0), start_(Clock::now()),
        last_print_(start_) {}

  template <class RiserT> void report(const RiserT& r, std::int64_t end_step, bool final) {
    if (quiet_) return;
    const double wall = std::chrono::duration<double>(Clock::now() - start_).count();
    const double done =
        end_step > 0 ? static_cast<double>(r.counters().step) / static_cast<double>(end_step) : 1.0;
    const double eta = done > 0 ? wall * (1.0 - done) / done : 0.0;
    const double dt_sim = r.time() - last_t_;
    const double rate =
        dt_sim > 0 ? static_cast<double>(r.counters().particle_collisions - last_coll_) / dt_sim
                   : 0.0;
    const std::string line =
        fmt::format("t = {:7.3f} s  wall {:7.1f} s  ETA {:7.1f} s  in riser {:6d}  exited {:7d}  "
                    "collisions/s {:9.0f}",
                    r.time(), wall, eta, r.particles().size(), r.counters().exited, rate);
    if (tty_) {
      if (!final && std::chrono::duration<double>(Clock::now() - last_print_).count() <= 0.5)
        return;
      std::printf("\r%s", line.c_str());
      if (final) std::printf("\n");
      last_print_ = Clock::now();
    } else {
      const int decile = static_cast<int>(std::floor(done * 10.0 + 1e-9));
      if (decile == last_decile_ && !final) return;
      if (decile != last_decile_) std::printf("%s\n", line.c_str());
      last_decile_ = decile;
    }
    std::fflush(stdout);
    last_coll_ = r.counters().particle_collisions;
    last_t_ = r.time();
  }

private:
  bool quiet_, tty_;
  int last_decile_ = -1;
  Clock::time_point start_, last_print_;
  std::uint64_t last_coll_ = 0;
  double last_t_ = 0;
};

/// The series files (.pvd) of the frames that exist in the work directory.
inline void write_series(const fs::path& work, const Frames& particles, const Frames& gas) {
  const auto existing = [&](const Frames& v) {
    Frames out;
    for (const auto& f : v)
      if (fs::exists(work / f.second)) out.push_back(f);
    return out;
  };
  write_file_atomically(work / "particles.pvd", pvd_text(existing(particles)));
  write_file_atomically(work / "gas.pvd", pvd_text(existing(gas)));
}

inline std::string frame_name(const char* dir, std::int64_t step) {
  return fmt::format("{}/{}_{:08d}.{}", dir, dir, step, dir[0] == 'p' ? "vtp" : "vtr");
}

template <class RiserT> void print_phase_times(const RiserT& r, double wall) {
  const auto& t = r.times().seconds;
  double total = 0;
  for (double v : t) total += v;
  std::printf("\nphase timing (wall seconds)\n");
  for (std::size_t i = 0; i < t.size(); ++i)
    std::printf("  %-16s %9.3f  %5.1f %%\n", coupling::PhaseTimes::names[i], t[i],
                total > 0 ? 100.0 * t[i] / total : 0.0);
  std::printf("  %-16s %9.3f  (run %.3f s, %.1f wall s per simulated s)\n", "total", total, wall,
              r.time() > 0 ? wall / r.time() : 0.0);
}

/// The sweep `KEY=V1,V2,...` as (key, values); checked, not yet applied.
struct Sweep {
  std::string key;
  std::vector<std::string> values;
};

inline Sweep parse_sweep(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError(fmt::format("sweep = \"{}\" must be KEY=V1,V2,...", text));
  Sweep s;
  const coupling::CaseKey* k = coupling::find_key(text.substr(0, eq));
  s.key = k ? std::string(k->name) : text.substr(0, eq);
  if (!k || k->role == coupling::KeyRole::driver)
    throw InputError(fmt::format("sweep key \"{}\" is not a key that can be swept", s.key));
  std::string cur;
  for (char ch : text.substr(eq + 1) + ",") {
    if (ch == ',') {
      if (cur.empty()) throw InputError(fmt::format("sweep = \"{}\" has an empty value", text));
      s.values.push_back(cur);
      cur.clear();
    } else if (ch != ' ') {
      cur += ch;
    }
  }
  return s;
}

/// The case of one sweep value: the base case with KEY = value, into DIR/KEY=value.
inline coupling::RiserConfig sweep_case(const coupling::RiserConfig& base, const Sweep& s,
                                        const std::string& value) {
  coupling::RiserConfig c = base;
  coupling::set_key(c, s.key, value);
  c.sweep.clear();
  c.output = (fs::path(base.output) / (s.key + "=" + value)).string();
  return c;
}

/// DIR must not be a file, and if it exists it must look like a previous riser output.
inline void check_output_target(const fs::path& dir) {
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw InputError(fmt::format("output = \"{}\" exists and is not a directory", dir.string()));
  if (fs::is_directory(dir) && !fs::is_empty(dir) && !fs::exists(dir / "summary.json") &&
      !fs::exists(dir / "sweep_orientation.csv"))
    throw InputError(fmt::format("output = \"{}\" is a non-empty directory that is not a riser "
                                 "output; refusing to replace it",
                                 dir.string()));
}

/// The signal that asked the run to stop (0: none); set only by on_stop_signal. A lock-free
/// atomic: async-signal-safe, and the handler may run on any thread (OpenMP's workers).
inline std::atomic<int> stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

inline void on_stop_signal(int sig) noexcept { stop_signal.store(sig, std::memory_order_relaxed); }

/// While alive: SIGINT and SIGTERM set stop_signal (once each: SA_RESETHAND gives the default
/// action back, so a second Ctrl-C ends the program at once); the previous handlers afterwards.
class StopSignals {
public:
  StopSignals() {
    stop_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = &on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART | SA_RESETHAND; // I/O in progress continues
    for (std::size_t i = 0; i < signals_.size(); ++i)
      installed_[i] = sigaction(signals_[i], &sa, &previous_[i]) == 0;
  }
  ~StopSignals() {
    for (std::size_t i = 0; i < signals_.size(); ++i)
      if (installed_[i]) sigaction(signals_[i], &previous_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

private:
  static constexpr std::array<int, 2> signals_{SIGINT, SIGTERM};
  std::array<struct sigaction, 2> previous_{};
  std::array<bool, 2> installed_{};
};

inline const char* signal_name(int sig) noexcept {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal";
}

/// A word as a POSIX shell reads it back (single quotes unless it needs none).
inline std::string shell_word(const std::string& w) {
  const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string_view("-_./=,:+@%").find(c) != std::string_view::npos;
  });
  if (plain) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// The command that continues the case `c` from `checkpoint` into `output`: every key whose value
/// in effect differs from the default's (so the case fingerprint agrees), absolute paths.
inline std::string resume_command(const coupling::RiserConfig& c, const fs::path& checkpoint,
                                  const fs::path& output) {
  const coupling::RiserConfig defaults{};
  std::string cmd = "riser";
  for (const coupling::CaseKey& k : coupling::case_keys) {
    if (k.role == coupling::KeyRole::driver) continue;
    if (!coupling::key_in_use(k, c)) continue; // e.g. stats-from beside stats-at: refused
    const std::string v = coupling::value_text(k.value(c));
    if (v == coupling::value_text(k.value(defaults))) continue;
    if (!k.flag.empty()) {
      if (v == (k.flag_sets ? "on" : "off")) {
        const std::string_view f = k.flag.substr(k.flag.rfind(',') + 1);
        cmd += " " + std::string(f);
      }
      continue;
    }
    cmd += " --" + std::string(k.name) + " " + shell_word(v);
  }
  std::error_code ec;
  const fs::path ck = fs::absolute(checkpoint, ec), out = fs::absolute(output, ec);
  cmd += " --restart " + shell_word(ck.lexically_normal().string());
  cmd += " --output " + shell_word(out.lexically_normal().string());
  return cmd;
}

} // namespace detail

/// One simulation of the Riser `r` (initialised here, or already restored when `restarted`) into
/// the directory `work` (which exists). Returns what a regime map lists of it. Stops at the
/// first step boundary after SIGINT/SIGTERM (StopSignals) and throws Interrupted.
/// With a decomposition (r.decompose() called: every rank runs this), the files are the root's,
/// written from the whole state (Riser::with_global_state), the progress line is printed at each
/// tenth of the run, and a stop signal is agreed on by every rank before it acts.
template <class Model>
CaseResult run_case(coupling::Riser<Model>& r, const coupling::RiserConfig& cfg,
                    const std::filesystem::path& work, bool restarted) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
#if defined(_OPENMP)
  omp_set_num_threads(static_cast<int>(cfg.threads));
#endif
  const coupling::SlabDecomposition* dec = r.decomposition();
  const bool root = !dec || dec->is_root();
  if (!restarted) r.initialise();
  if (root) {
    ensure_directory(work / "particles");
    if (cfg.gas_phase_on) ensure_directory(work / "gas");
  }

  const std::int64_t end_step = r.steps_for(cfg.end_time);
  const auto every = [&r](double interval) {
    return interval > 0 ? std::max<std::int64_t>(1, r.steps_for(interval)) : std::int64_t{0};
  };
  const std::int64_t write_steps = every(cfg.write_every);
  const std::int64_t ckpt_steps = every(cfg.checkpoint_every);
  detail::Frames pframes, gframes;
  // the frames of the schedule before a restart (their files are kept in the work directory)
  if (write_steps > 0)
    for (std::int64_t s = 0; s < r.counters().step; s += write_steps) {
      pframes.emplace_back(static_cast<double>(s) * cfg.dt, detail::frame_name("particles", s));
      gframes.emplace_back(static_cast<double>(s) * cfg.dt, detail::frame_name("gas", s));
    }
  const auto write_frame = [&] {
    r.with_global_state([&](const coupling::Riser<Model>& g) {
      const std::int64_t s = g.counters().step;
      const std::string pf = detail::frame_name("particles", s);
      write_file_atomically(work / pf,
                            [&](std::ostream& o) { write_particles_vtp(o, g.particles()); });
      pframes.emplace_back(g.time(), pf);
      if (g.gas_solver()) {
        const std::string gf = detail::frame_name("gas", s);
        write_file_atomically(work / gf,
                              [&](std::ostream& o) { write_gas_vtr(o, *g.gas_solver()); });
        gframes.emplace_back(g.time(), gf);
      }
      detail::write_series(work, pframes, gframes);
    });
  };
  const auto write_checkpoint = [&] {
    r.with_global_state([&](const coupling::Riser<Model>& g) {
      write_checkpoint_file(work / "checkpoint.bin",
                            [&g](std::ostream& o) { g.write_checkpoint(o); });
    });
  };
  const auto wall_s = [&] { return std::chrono::duration<double>(Clock::now() - t_start).count(); };
  // a stop request: the state at this step boundary, and how to continue from it
  const auto stop = [&](int sig) {
    write_checkpoint();
    const std::string line = fmt::format(
        "interrupted by {} at t = {} s (step {} of {}); checkpoint written; continue with: {}",
        detail::signal_name(sig), r.time(), r.counters().step, end_step,
        detail::resume_command(cfg, work / "checkpoint.bin", cfg.output));
    r.with_global_state([&](const coupling::Riser<Model>& g) {
      write_file_atomically(work / "summary.json", summary_json(g, wall_s(), restarted, true));
      write_file_atomically(work / "INTERRUPTED.txt", line + "\n");
    });
    throw Interrupted(sig, line);
  };
  // the signal every rank acts on: the largest any rank received (one reduction per step)
  const auto stop_requested = [&] {
    const int sig = detail::stop_signal.load(std::memory_order_relaxed);
    if (!dec) return sig;
    return static_cast<int>(dec->communicator().max(static_cast<double>(sig)));
  };

  // SIGINT/SIGTERM stop at a step boundary from here on (not during the initial steady gas
  // solve, which can take long on a large grid and has nothing to save: it ends the program)
  const detail::StopSignals signals;
  detail::Progress progress(cfg.quiet);
  const auto progress_report = [&](const coupling::Riser<Model>& g, std::int64_t end, bool final) {
    progress.report(g, end, final);
  };
  int last_tenth = -1;
  const auto report = [&](bool final) {
    if (!dec) return progress_report(r, end_step, final);
    const int tenth = end_step > 0 ? static_cast<int>(10 * r.counters().step / end_step) : 10;
    if (!final && tenth == last_tenth) return;
    last_tenth = tenth;
    r.with_global_state(
        [&](const coupling::Riser<Model>& g) { progress_report(g, end_step, final); });
  };
  if (write_steps > 0 && r.counters().step % write_steps == 0 && !restarted) write_frame();
  while (r.counters().step < end_step) {
    if (const int sig = stop_requested()) stop(sig);
    r.step();
    const std::int64_t s = r.counters().step;
    if (write_steps > 0 && s % write_steps == 0) write_frame();
    if (ckpt_steps > 0 && s % ckpt_steps == 0) write_checkpoint();
    report(false);
  }
  if (write_steps == 0 || r.counters().step % write_steps != 0) write_frame();
  report(true);

  const double wall = wall_s();
  CaseResult result;
  r.with_global_state([&](const coupling::Riser<Model>& g) {
    write_file_atomically(work / "orientation.csv", orientation_csv(g.orientation()));
    write_file_atomically(work / "orientation_series.csv", orientation_series_csv(g.orientation()));
    write_file_atomically(work / "exit_time.csv", exit_time_csv(g.exit_times()));
    if (g.gas_solver())
      write_file_atomically(work / "gas_profiles.csv", gas_profiles_csv(*g.gas_solver()));
    write_file_atomically(work / "summary.json", summary_json(g, wall, restarted));
    std::error_code ec;
    std::filesystem::remove(work / "INTERRUPTED.txt", ec); // a continued run has completed
    if (!cfg.quiet) detail::print_phase_times(g, wall);
    result = case_result(g);
  });
  return result;
}

/// The whole run of the case `cfg` (or of its sweep) into cfg.output, as the header says.
/// choose(c) returns a std::variant of model bundles: the one to run for the case c. With `dec`
/// (every rank of an MPI run calls this with its SlabDecomposition) each case's Riser is
/// decomposed once built (and restored), and the directories and files are the root rank's.
template <class Choose>
void run_riser(coupling::RiserConfig cfg, Choose&& choose,
               coupling::SlabDecomposition* dec = nullptr) {
  const bool root = !dec || dec->is_root();
  namespace fs = std::filesystem;
  // 1. before any work (with a decomposition every rank checks, and all stop if any refuses:
  // a rank that stopped alone would leave the others waiting in a collective)
  std::optional<detail::Sweep> sweep;
  bool restart = false;
  std::string payload;
  {
    std::string refusal;
    try {
      if (cfg.no_particles) cfg.particles = 0;
      coupling::validate(cfg);
      detail::check_output_target(cfg.output);
      if (!cfg.sweep.empty()) {
        sweep = detail::parse_sweep(cfg.sweep);
        if (!cfg.restart.empty()) throw InputError("restart and sweep cannot be combined");
        for (const auto& v : sweep->values) {
          const coupling::RiserConfig c = detail::sweep_case(cfg, *sweep, v);
          coupling::validate(c);
          if (dec) coupling::validate_decomposition(c, dec->ranks());
        }
      } else if (dec) {
        coupling::validate_decomposition(cfg, dec->ranks());
      }
      restart = !cfg.restart.empty();
      if (restart) payload = read_checkpoint_file(cfg.restart);
    } catch (const InputError& e) {
      refusal = e.what();
      if (!dec) throw;
    }
    if (dec && dec->communicator().max(refusal.empty() ? 0.0 : 1.0) > 0.0)
      throw InputError(refusal.empty() ? std::string("another rank refused the input") : refusal);
  }

  const fs::path dir = cfg.output;
  const fs::path work = cfg.output + ".partial";
  bool work_created = false;
  const auto make_work = [&] {
    if (!root) return;
    if (!restart && fs::exists(work)) fs::remove_all(work);
    work_created = !fs::exists(work);
    ensure_directory(work);
  };
  // the case c into `into`: the Riser built (and restored: still before any work) first
  const auto simulate = [&](const coupling::RiserConfig& c, const fs::path& into,
                            const auto& before_work) {
    return std::visit(
        [&](auto model) {
          using M = decltype(model);
#if defined(_OPENMP)
          omp_set_num_threads(static_cast<int>(c.threads));
#endif
          coupling::Riser<M> r(c);
          if (restart) restore_checkpoint(r, payload, c.restart);
          if (dec) r.decompose(*dec);
          before_work();
          return run_case<M>(r, c, into, restart);
        },
        choose(c));
  };
  try {
    if (!sweep) {
      simulate(cfg, work, make_work); // 2. the work directory, once the restart is restored; 3.
    } else {
      make_work(); // 2.
      std::string csv = "value,theta_lo_deg,theta_hi_deg,fraction\n";
      std::string regime = sweep_regime_header();
      for (const auto& v : sweep->values) { // 3. each case of the sweep
        const coupling::RiserConfig c = detail::sweep_case(cfg, *sweep, v);
        const std::string sub = fs::path(c.output).filename().string();
        if (!cfg.quiet && root) std::printf("== %s\n", sub.c_str());
        const CaseResult res = simulate(c, work / sub, [&] {
          if (root) ensure_directory(work / sub);
        });
        const coupling::OrientationStatistics& st = res.orientation;
        regime += sweep_regime_row(v, res);
        for (int b = 0; b < coupling::n_theta_bins; ++b)
          csv += fmt::format("{},{},{},{}\n", v, b * coupling::theta_bin_deg,
                             (b + 1) * coupling::theta_bin_deg,
                             csv_number(st.fraction(coupling::OrientationStatistics::up, b)));
      }
      if (root) {
        write_file_atomically(work / "sweep_orientation.csv", csv);
        write_file_atomically(work / "sweep_regime.csv", regime);
        write_file_atomically(work / "sweep_key.txt", sweep->key + "\n");
      }
    }
    // 4. publish
    if (root) {
      if (fs::exists(dir)) fs::remove_all(dir);
      fs::rename(work, dir);
    }
  } catch (const InputError&) { // e.g. a checkpoint of another case: nothing was run
    std::error_code ec;
    if (work_created) fs::remove_all(work, ec);
    throw;
  } catch (const Interrupted&) { // the checkpoint and INTERRUPTED.txt are in DIR.partial/
    throw;
  } catch (const std::exception& e) {
    throw RunFailed(fmt::format("{} (partial results in {})", e.what(), work.string()));
  }
  if (!cfg.quiet && root) std::printf("results in %s\n", dir.string().c_str());
}

} // namespace matchstick::io
