// loadkit: the command-line front end. See `loadkit --help`.
#include <cstdio>
#include <exception>

#include "cli/commands.h"
#include "engine/fingerprint.h"

int main(int argc, char** argv) {
  engine::pin_eigen_cache_sizes();
  CLI::App app{"loadkit: deterministic object-interaction RL from first-person pixels"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  cli::add_version_command(app);
  cli::add_solve_command(app);
  cli::add_render_command(app);
  cli::add_record_command(app);
  cli::add_replay_command(app);
  cli::add_diff_command(app);
  cli::add_train_command(app);
  cli::add_eval_command(app);
  cli::add_slim_command(app);
  cli::add_explain_command(app);
  cli::add_view_command(app);
  cli::add_report_command(app);
  cli::add_dataset_command(app);
  cli::add_probe_command(app);
  cli::add_sweep_command(app);
  // `loadkit bench <what>`: each module adds its benchmark as a sub-subcommand here.
  CLI::App* bench = app.add_subcommand("bench", "Measure speed and allocations (JSON output)");
  bench->require_subcommand(1);
  cli::add_bench_env_command(*bench);
  cli::add_bench_nets_command(*bench);
  cli::add_bench_train_command(*bench);
  cli::add_bench_render_command(*bench);
  cli::add_bench_explore_command(*bench);
  cli::add_bench_reach_command(*bench);
  (void)bench;
  cli::check_every_number(app);  // every numeric flag refuses -1, overflow, NaN (number_flags.h)
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
      known |= sub->get_name() == argv[1];
    if (!known) {
      std::fprintf(stderr, "loadkit: unknown subcommand '%s' (see loadkit --help)\n", argv[1]);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "loadkit: %s (see loadkit --help)\n", e.what());
    return 2;
  } catch (const cli::Exit& e) {
    std::fprintf(stderr, "loadkit: %s\n", e.what());
    return e.status;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "loadkit: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
