// riser — the coupled CFD-DEM simulation of the paper's circulating fluidized bed riser
// (Cai et al. 2016; MODEL.md; issue 6).
//
//   riser [CASE.toml] [options]
//
// With no arguments: the paper's case (Tables 1–2) for 5 s with the sound model. Every option is
// also a key of the TOML case file (same spelling, e.g. `end-time = 2.0`, `grid = [5, 5, 30]`,
// `stats-at = [1.48, 1.51, 1.54, 1.57]`);
// the command line wins. The keys, their ranges and help are the table of
// include/matchstick/coupling/case_keys.hpp; the run (frames, checkpoints, progress, sweep,
// DIR.partial → DIR) is io::run_riser (include/matchstick/io/run.hpp). This program reads the
// command line and the case file into a RiserConfig and chooses the model bundle.
// Bad input stops before any work with a message naming the key, the value and the allowed
// range, exit status 2, and no output directory; a run that fails later exits 1. SIGINT or
// SIGTERM stops the run at the next step boundary with a final checkpoint, summary.json
// ("interrupted": true) and DIR.partial/INTERRUPTED.txt, the line (also printed) with the command
// that continues it; exit status 128 + the signal's number (130 SIGINT, 143 SIGTERM).
// Built with MPI (MATCHSTICK_WITH_MPI), `mpirun -np N riser …` divides the run among N ranks by
// z-slabs (coupling/slab_decomposition.hpp) with the same results as one process; rank 0 writes
// every file and prints; a failure after the start on one rank aborts them all (MPI_Abort). Run
// alone (no launcher's variables in the environment) it does not initialise MPI.
#include <matchstick/coupling/case_keys.hpp>
#include <matchstick/coupling/models.hpp>
#include <matchstick/io/run.hpp>
#if defined(MATCHSTICK_WITH_MPI)
#include <matchstick/parallel/mpi_communicator.hpp>
#endif

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <toml++/toml.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

using namespace matchstick;
using namespace matchstick::coupling;

namespace {

/// The model chosen ONCE: a std::variant over the whole simulation types, visited around the run.
using AnyModel =
    std::variant<PaperModel, SoundModel, ModelOf<FanDrag, StrongeImpulse>,
                 ModelOf<HolzerSommerfeldDrag, SmithImpulse>,
                 ModelOf<SchillerNaumannDrag, SmithImpulse>,
                 ModelOf<SchillerNaumannDrag, StrongeImpulse>, ModelOf<CrossFlowDrag, SmithImpulse>,
                 ModelOf<CrossFlowDrag, StrongeImpulse>>;

AnyModel choose_model(const RiserConfig& c) {
  const bool smith = c.impulse_choice() == ImpulseKind::smith;
  switch (c.drag_choice()) {
  case DragKind::fan:
    return smith ? AnyModel{PaperModel{}} : AnyModel{ModelOf<FanDrag, StrongeImpulse>{}};
  case DragKind::holzer_sommerfeld:
    return smith ? AnyModel{ModelOf<HolzerSommerfeldDrag, SmithImpulse>{}} : AnyModel{SoundModel{}};
  case DragKind::schiller_naumann:
    return smith ? AnyModel{ModelOf<SchillerNaumannDrag, SmithImpulse>{}}
                 : AnyModel{ModelOf<SchillerNaumannDrag, StrongeImpulse>{}};
  case DragKind::cross_flow:
    break;
  }
  return smith ? AnyModel{ModelOf<CrossFlowDrag, SmithImpulse>{}}
               : AnyModel{ModelOf<CrossFlowDrag, StrongeImpulse>{}};
}

/// A TOML value as the text set_key() reads; a value of the wrong type names the key and the type.
std::string toml_text(const toml::node& node, const CaseKey& k, const std::string& path) {
  const bool integral = k.kind == KeyKind::integer || k.kind == KeyKind::triple_int;
  std::string text;
  const auto number = [&](const toml::node& n) {
    if (auto i = n.value_exact<std::int64_t>())
      text += std::to_string(*i);
    else if (auto d = n.value_exact<double>(); d && !integral)
      text += fmt::format("{:.17g}", *d);
    else
      return false;
    return true;
  };
  const toml::array* arr = node.as_array();
  bool ok = false;
  switch (k.kind) {
  case KeyKind::real:
  case KeyKind::integer:
    ok = number(node);
    break;
  case KeyKind::boolean:
    if (auto b = node.value_exact<bool>()) {
      text = *b ? "on" : "off";
      ok = true;
      break;
    }
    [[fallthrough]]; // "on" / "off" as strings
  case KeyKind::text:
    if (auto s = node.value_exact<std::string>()) {
      text = *s;
      ok = true;
    }
    break;
  case KeyKind::triple_int:
  case KeyKind::triple_real:
    if (!arr || arr->size() != 3) break;
    ok = number(*arr->get(0)) && (text += ",", number(*arr->get(1))) &&
         (text += ",", number(*arr->get(2)));
    break;
  case KeyKind::list_real: // an array of numbers ([] is refused by the key), or a preset's name
    if (auto s = node.value_exact<std::string>(); s && !k.presets.empty()) {
      text = *s;
      ok = true;
    } else if (arr) {
      ok = true;
      for (std::size_t i = 0; i < arr->size() && ok; ++i) {
        if (i) text += ",";
        ok = number(*arr->get(i));
      }
    }
    break;
  }
  if (ok) return text;
  const char* want[] = {"a number",
                        "an integer",
                        "a string",
                        "true or false",
                        "an array of three integers",
                        "an array of three numbers",
                        "an array of numbers, or the name of a list"};
  const bool short_array = (k.kind == KeyKind::triple_int) && (!arr || arr->size() != 3);
  throw InputError(fmt::format("case file {}: key \"{}\" must be {}", path, k.name,
                               short_array ? want[5] : want[static_cast<int>(k.kind)]));
}

/// Applies a TOML case file: every key must be known and of the right type.
void apply_toml(RiserConfig& c, const std::string& path) {
  if (!std::filesystem::exists(path))
    throw InputError(fmt::format("case file \"{}\" does not exist", path));
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(
        fmt::format("case file {}: {} (line {})", path, e.description(), e.source().begin.line));
  }
  for (auto&& [name, node] : tbl) {
    const CaseKey* k = find_key(name.str());
    if (!k) throw InputError(fmt::format("case file {}: unknown key \"{}\"", path, name.str()));
    k->set(*k, c, toml_text(node, *k, path));
  }
}

bool is_root = true; ///< this process prints the errors (rank 0 of an MPI run)

int fail(const char* what, const std::exception& e, int status) {
  if (is_root) std::fprintf(stderr, "riser: %s: %s\n", what, e.what());
  return status;
}

} // namespace

int main(int argc, char** argv) {
#if defined(MATCHSTICK_WITH_MPI)
  // under mpirun only: run alone, the program stays one process without MPI at all
  std::optional<parallel::MpiSession> mpi;
  std::optional<parallel::MpiCommunicator> comm;
  std::optional<SlabDecomposition> slabs;
  if (parallel::MpiSession::launched()) {
    mpi.emplace(argc, argv);
    comm.emplace();
    is_root = comm->rank() == 0;
    if (comm->size() > 1) slabs.emplace(*comm);
  }
  SlabDecomposition* dec = slabs ? &*slabs : nullptr;
#else
  SlabDecomposition* dec = nullptr;
#endif
  CLI::App app{"riser: CFD-DEM of rigid cylinders in the paper's CFB riser (Cai et al. 2016)"};
  std::string case_file;
  app.add_option("case", case_file, "TOML case file (keys = the long option names)");
  std::vector<std::pair<const CaseKey*, std::string>> given; // the command line, in order
  for (const CaseKey& k : case_keys) {
    if (k.flag.empty())
      app.add_option_function<std::string>(
             "--" + std::string(k.name),
             [&given, &k](const std::string& v) { given.emplace_back(&k, v); }, describe(k))
          ->type_name(value_spelling(k));
    else
      app.add_flag_callback(
          std::string(k.flag), [&given, &k] { given.emplace_back(&k, k.flag_sets ? "on" : "off"); },
          describe(k));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail("error", e, 2);
  }

  RiserConfig cfg;
  try {
    // OMP_NUM_THREADS (its first entry) is the default thread count; the case file and
    // --threads override it.
    if (const char* env = std::getenv("OMP_NUM_THREADS"); env && *env) {
      try {
        std::string first;
        for (const char* p = env; *p && *p != ','; ++p)
          if (*p != ' ') first += *p;
        set_key(cfg, "threads", first);
      } catch (const InputError& e) {
        throw InputError(std::string("environment OMP_NUM_THREADS: ") + e.what());
      }
    }
    if (!case_file.empty()) apply_toml(cfg, case_file);
    for (const auto& [k, v] : given) k->set(*k, cfg, v);
    io::run_riser(cfg, choose_model, dec);
  } catch (const InputError& e) { // every rank refuses the same input, before any work
    return fail("error", e, 2);
  } catch (const io::Interrupted& e) { // SIGINT/SIGTERM: checkpoint written, DIR.partial/ left
    if (is_root) std::fprintf(stderr, "riser: %s\n", e.what());
    return e.exit_status();
  } catch (const std::exception& e) {
    const int status = fail("failed", e, 1);
#if defined(MATCHSTICK_WITH_MPI)
    if (comm && comm->size() > 1) { // the other ranks may be waiting in a collective
      std::fprintf(stderr, "riser: rank %d: %s\n", comm->rank(), e.what());
      MPI_Abort(MPI_COMM_WORLD, status);
    }
#endif
    return status;
  }
  return 0;
}
