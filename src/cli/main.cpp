// visgrad: gradients of path-traced images with respect to parameters that move visibility.
#include <cstdio>
#include <exception>

#include "cli/cli_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "visgrad: a testbed for gradients of path-traced images with respect to scene parameters that move\n"
      "visibility: naive AD, finite differences, reparameterization (Loubet et al. 2019) and edge sampling\n"
      "(Li et al. 2018) on one scene model, sampler and path tracer. 'visgrad estimators' lists them."};
  app.require_subcommand(1);
  vg::cli::add_render_command(app);
  vg::cli::add_compare_command(app);
  vg::cli::add_experiment_command(app);
  vg::cli::add_optimize_command(app);
  vg::cli::add_info_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "visgrad: error: %s\n", e.what());
    return 1;
  } catch (...) {  // nothing throws anything else, but an escaping exception would abort without a word
    std::fprintf(stderr, "visgrad: error: unknown exception\n");
    return 1;
  }
  return 0;
}
