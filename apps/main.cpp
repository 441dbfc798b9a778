// elbow: command-line entry point. Exit codes: 0 ok, 2 bad input, 3 not converged/untrusted, 1 internal.
#include <malloc.h>

#include <cstdio>
#include <exception>

#include "apps/commands.hpp"
#include "common/errors.hpp"

namespace {

// Applied to every option of every command, so no option can forget it: an empty value
// ("--alpha-b ''", "--table ''") would otherwise parse as 0 or fall back to a default.
void reject_empty_values(CLI::App& app) {
  const CLI::Validator non_empty(
      [](std::string& value) { return value.empty() ? std::string("empty value") : std::string(); }, "");
  for (CLI::Option* opt : app.get_options())
    if (opt->get_type_size_min() > 0) opt->check(non_empty);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) reject_empty_values(*sub);
}

}  // namespace

int main(int argc, char** argv) {
  // UMFPACK allocates and frees its numeric factors (tens of MB) at every factorisation.
  // Above glibc's mmap threshold each one is fresh zeroed pages; kept in the heap they are
  // reused: system time of a triceps solve fell from 2.1–2.9 s to 0.2 s (wall 12.4–18.7 s to
  // 10.5–11.2 s). Debian 12's glibc 2.36 accepts both values (mallopt returns 1); where a libc
  // refuses them nothing changes but the speed, so the return values are not errors.
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // The tabulator's solver threads allocate from glibc's per-thread arenas, whose 64 MB heaps
  // are unmapped as soon as they fall empty whatever M_TRIM_THRESHOLD says (only the top pad
  // holds them). A pad of a whole heap keeps them: on the triceps job 54:65 with 2 threads,
  // minor page faults fell from 634 000 to 41 000 and system time from 4.3 s to 0.4 s.
  mallopt(M_TOP_PAD, 64 << 20);
  CLI::App app{"elbow: continuum-mechanical elbow simulator (biceps/triceps FE, force tables, equilibrium)"};
  app.require_subcommand(1);
  // Flags take no value: "--json=2" is an error, not "true" (inherited by every subcommand).
  app.option_defaults()->disable_flag_override();
  elbow::app::register_material_command(app);
  elbow::app::register_block_command(app);
  elbow::app::register_equilibrium_commands(app);
  elbow::app::register_demo_command(app);
  elbow::app::register_muscle_commands(app);
  elbow::app::register_calibrate_command(app);
  elbow::app::register_tabulate_command(app);
  elbow::app::register_compare_command(app);
  elbow::app::register_export_commands(app);
  elbow::app::register_serve_command(app);
  reject_empty_values(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "elbow: error: %s\n", e.what());
    return 2;
  } catch (const elbow::InputError& e) {
    std::fprintf(stderr, "elbow: error: %s\n", e.what());
    return 2;
  } catch (const elbow::NotConverged& e) {
    std::fprintf(stderr, "elbow: not converged: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "elbow: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
