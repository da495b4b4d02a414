#pragma once
// Every place of a JSON document as a JSON pointer: what the mutation test (robustness_test.cpp) and the
// scene loader's fuzz target (fuzz/scene_loader_fuzz.cpp) draw the place of a mutation from.
#include <nlohmann/json.hpp>
#include <vector>

namespace vg::test {

/// All places below `at` in j (the root itself excluded), depth first.
inline void collect_places(const nlohmann::json& j, const nlohmann::json::json_pointer& at,
                           std::vector<nlohmann::json::json_pointer>& out) {
  if (!at.empty()) out.push_back(at);
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) collect_places(*it, at / it.key(), out);
  else if (j.is_array())
    for (size_t i = 0; i < j.size(); ++i) collect_places(j[i], at / i, out);
}

}  // namespace vg::test
