// visgrad params SCENE, visgrad estimators [--options-markdown].
#include <cstdio>

#include "cli/cli_common.h"
#include "estimators/option_table.h"
#include "scene/scene_loader.h"

namespace vg::cli {

void add_info_commands(CLI::App& app) {
  auto* params = app.add_subcommand("params", "list the differentiable parameters of a scene");
  static std::string scene_path;
  params->add_option("scene", scene_path, "scene file (JSON)")->required();
  params->callback([] {
    Scene scene = load_scene(scene_path);
    std::printf("%-32s %-12s %s\n", "parameter", "moves edges", "unit");
    for (const auto& p : list_parameters(scene))
      std::printf("%-32s %-12s %s\n", p.name.c_str(), p.moves_discontinuity ? "yes" : "no", p.unit.c_str());
  });

  auto* est = app.add_subcommand("estimators", "list the gradient estimators");
  static bool markdown = false;
  est->add_flag("--options-markdown", markdown,
                "print the estimator options' table (docs/cli.md) instead, as Markdown");
  est->callback([] {
    if (markdown) {
      std::fputs(estimator_options_markdown().c_str(), stdout);
      return;
    }
    for (const auto& e : estimator_registry())
      std::printf("%-8s %s\n", e->name().c_str(), e->description().c_str());
  });
}

}  // namespace vg::cli
