#pragma once
// The estimator options, each defined once (docs/design.md § Estimators): its name, kind, range, default,
// help and which estimators read it. The command line's flags, the Python module's option keys and their
// docstring, and the option table of docs/cli.md are all made from this table (a test checks the docs).
#include <functional>
#include <string>
#include <vector>

#include "estimators/estimator.h"

namespace vg {

struct OptionSpec {
  enum class Kind { kInt, kReal, kFlag };
  std::string name;  ///< the command line's, without "--" ("aux-rays"); Python's key has '_' for '-'
  Kind kind = Kind::kReal;
  std::string estimators;  ///< who reads it ("reparam, hybrid")
  std::string help;        ///< one sentence, without the default
  double lo = 0, hi = 0;   ///< the accepted range, both included (numbers only)
  std::string default_text;
  /// Sets it in o: the number, or for a flag (given as 1) whatever turning it on means.
  std::function<void(EstimatorOptions& o, double value)> set;

  /// The Python key: the name with '_' for '-'.
  std::string key() const;
};

/// Every estimator option, in the order the help and the docs list them.
const std::vector<OptionSpec>& estimator_options_table();
/// The option named `name` (command-line or Python spelling), or null.
const OptionSpec* find_estimator_option(const std::string& name);
/// Sets option `spec` to value in o, checking kind and range; throws std::invalid_argument
/// ("--aux-rays: 9 is not in [1, 8]", "--aux-rays: 2.5 is not an integer").
void set_estimator_option(EstimatorOptions& o, const OptionSpec& spec, double value);
/// The table as Markdown (option | estimators | meaning | default), as docs/cli.md shows it.
std::string estimator_options_markdown();

}  // namespace vg
