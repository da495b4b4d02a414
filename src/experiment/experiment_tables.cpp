#include "experiment/experiment_tables.h"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/csv.h"

namespace vg {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string number(const json& v, const char* format) {
  if (!v.is_number()) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v.get<double>());
  return buf;
}

// A CSV field: plain numbers as they are, null as empty, strings quoted.
std::string csv_value(const json& v) {
  if (v.is_null()) return "";
  return v.is_string() ? csv_quoted(v.get<std::string>()) : v.dump();
}

}  // namespace

void collect_experiment(const ExperimentSpec& spec, const std::vector<Cell>& cells,
                        const std::string& out_dir, const json& run) {
  const fs::path out(out_dir);
  std::vector<json> results(cells.size());
  size_t missing = 0;
  std::string first_missing;
  for (size_t i = 0; i < cells.size(); ++i) {
    const fs::path file = out / "cells" / cells[i].id / "compare.json";
    if (!fs::is_regular_file(file)) {
      if (missing++ == 0) first_missing = cells[i].id;
      continue;
    }
    try {
      results[i] = json::parse(read_text_file(file.string()));
    } catch (const json::parse_error& e) {
      throw std::runtime_error(file.string() + ": not valid JSON");
    }
  }
  if (missing > 0)
    throw std::runtime_error(std::to_string(missing) + " of " + std::to_string(cells.size()) +
                             " cells have no result in " + (out / "cells").string() +
                             " (first: " + first_missing + "); run them first");

  std::ostringstream csv, md;
  csv << "scene,param,spp,estimator,runs,time_s,mae_rel,rmse,bias_rel,std_rel,max_rel,proj,mae,ref_peak,"
         "nonfinite,"
         "reference_spp,reference_time_s,reference_error,images,refused,triangles,edges\n";
  md << "# " << spec.name << "\n\n";
  if (!spec.description.empty()) md << spec.description << "\n\n";
  md << spec.width << "×" << spec.height << ", "
     << (spec.reference_richardson ? "Richardson-extrapolated fd reference" : "fd reference") << " at "
     << spec.reference_spp << " spp (eps " << spec.fd_eps << "), " << spec.runs
     << (spec.runs == 1 ? " run" : " runs") << " per estimator"
     << (spec.settings.value("variant", "").empty() ? "" : " (--" + spec.settings.value("variant", "") + ")")
     << ".\n\n"
     << "| scene | param | spp | estimator | MAE_rel | ref. error | bias_rel | std_rel | max_rel | proj | "
        "time (s) | "
        "non-finite | images |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  size_t rows = 0;
  std::vector<std::string> refusals;
  for (size_t i = 0; i < cells.size(); ++i) {
    const Cell& c = cells[i];
    const json& rs = results[i].at("results");
    // A row per variant and parameter of the cell (one parameter, or several rendered together).
    for (const auto& param : c.params) {
      const std::string images =
          "cells/" + c.id + "/gradients" + (c.params.size() == 1 ? "" : "_" + param) + ".png";
      const json* ref = &results[i].at("reference");
      if (const auto refs = results[i].find("references"); refs != results[i].end())  // not a copy: ref
        for (const json& candidate : *refs)                                           // points into it
          if (candidate.value("param", "") == param) ref = &candidate;
      for (const auto* v : c.variants) {
        const auto it = std::find_if(rs.begin(), rs.end(), [&](const json& r) {
          return r.at("estimator") == v->estimator && r.value("param", param) == param;
        });
        if (it == rs.end())
          throw std::runtime_error((out / "cells" / c.id / "compare.json").string() + ": no result for " +
                                   v->estimator + " and " + param);
        const json& r = *it;
        const std::string refused = r.value("refused", "");
        csv << c.scene->name << ',' << param << ',' << c.spp << ',' << v->label << ',' << r.at("runs") << ','
            << csv_value(r.at("time_s")) << ',' << csv_value(r.at("mae_rel")) << ','
            << csv_value(r.at("rmse")) << ',' << csv_value(r.at("bias_rel")) << ','
            << csv_value(r.at("std_rel")) << ',' << csv_value(r.value("max_rel", json())) << ','
            << csv_value(r.value("proj", json())) << ',' << csv_value(r.value("mae", json())) << ','
            << csv_value(r.value("ref_peak", json())) << ',' << r.at("nonfinite") << ',' << ref->at("spp")
            << ',' << ref->at("time_s") << ',' << csv_value(ref->value("reference_error", json())) << ','
            << (refused.empty() ? images : "") << ',' << (refused.empty() ? "" : csv_value(refused)) << ','
            << csv_value(results[i].value("triangles", json())) << ','
            << csv_value(results[i].value("edges", json())) << "\n";
        md << "| " << c.scene->name << " | " << param << " | " << c.spp << " | " << v->label << " | ";
        if (!refused.empty()) {
          if (param == c.params.front()) refusals.push_back(c.scene->name + ", " + v->label + ": " + refused);
          md << "refused [" << refusals.size() << "] | - | - | - | - | - | - | - | - |\n";
        } else {
          if (r.at("mae_rel").is_null())  // a parameter whose reference is zero in view: no relative error
            md << "zero reference, MAE " << number(r.at("mae"), "%.3g") << " | - | - | - | - | - | ";
          else
            md << number(r.at("mae_rel"), "%.4f") << " | "
               << (ref->value("reference_error", json()).is_null()
                       ? "-"
                       : number(ref->at("reference_error"), "%.4f"))
               << " | " << number(r.at("bias_rel"), "%.4f") << " | "
               << (r.at("std_rel").is_null() ? "-" : number(r.at("std_rel"), "%.4f")) << " | "
               << (r.value("max_rel", json()).is_null() ? "-" : number(r.at("max_rel"), "%.3g")) << " | "
               << (r.value("proj", json()).is_null() ? "-" : number(r.at("proj"), "%.3f")) << " | ";
          md << number(r.at("time_s"), "%.3f") << " | " << r.at("nonfinite") << " | [png](" << images
             << ") |\n";
        }
        ++rows;
      }
    }
  }
  md << "\nEach images link: the cell's reference | estimators gradient row (blue negative, red positive, "
        "one "
        "symmetric scale); primal.png beside it.\n";
  if (!refusals.empty()) {
    md << "\nRefusals (the estimator's own message):\n\n";
    for (size_t k = 0; k < refusals.size(); ++k) md << k + 1 << ". " << refusals[k] << "\n";
  }
  bool notes = false;
  for (const auto& s : spec.scenes) notes |= !s.note.empty();
  if (notes) {
    md << "\nCases:\n\n";
    for (const auto& s : spec.scenes)
      if (!s.note.empty()) md << "- **" << s.name << "**: " << s.note << "\n";
  }
  json meta = run;
  meta["experiment"] = spec.name;
  meta["spec"] = spec.file;
  meta["settings"] = spec.settings;
  meta["cells"] = cells.size();
  meta["rows"] = rows;
  write_text_file((out / "table.csv").string(), csv.str());
  write_text_file((out / "table.md").string(), md.str());
  write_text_file((out / "meta.json").string(), meta.dump(2) + "\n");
}

}  // namespace vg
