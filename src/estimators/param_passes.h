#pragma once
// Many parameters in few renders: a list of K parameters is rendered in passes, each carrying the
// derivatives of up to kMaxJetWidth of them at once in Jet<N> (N one of the compiled kJetWidths). A pass of
// width N costs more than a single-parameter pass but much less than N of them (bench_render.cpp,
// render/displace_k*): passes of the widest width while 16 or more remain, then one pass of the narrowest
// width that holds the rest, its unused components left at zero.
#include <span>
#include <string>
#include <vector>

#include "core/parallel_tiles.h"
#include "core/scalar.h"
#include "render/adjoint.h"
#include "scene/parameters.h"

namespace vg {

struct ParamPass {
  size_t first = 0, count = 0;  ///< params[first, first + count)
  int width = 1;                ///< the pass's Jet width, ≥ count
};

/// The passes of k parameters, in order.
inline std::vector<ParamPass> param_passes(size_t k) {
  std::vector<ParamPass> out;
  for (size_t first = 0; first < k;) {
    const size_t left = k - first;
    int width = kMaxJetWidth;
    for (int w : kJetWidths)
      if (size_t(w) >= left) {
        width = w;
        break;
      }
    const size_t count = std::min(left, size_t(width));
    out.push_back({first, count, width});
    first += count;
  }
  return out;
}

/// f(width, pass) for each pass of params: width a std::integral_constant<int, N>, so that f can name
/// Jet<N>; pass the parameters of that pass.
template <class F>
void for_each_param_pass(std::span<const Parameter> params, F&& f) {
  for (const ParamPass& p : param_passes(params.size()))
    with_jet_width(p.width, [&](auto width) { f(width, p, params.subspan(p.first, p.count)); });
}

/// For progress lines: "object.translate.x", or "object.translate.x and 15 more".
inline std::string params_label(std::span<const Parameter> params) {
  if (params.empty()) return "";
  return params[0].name + (params.size() > 1 ? " and " + std::to_string(params.size() - 1) + " more" : "");
}

/// for_each_param_pass with what every estimator's pass starts from: the θ₀ scene with the pass's parameters
/// seeded (a SceneState<Jet<N>>; its scalar type is SceneState::Scalar) and the request's tile options,
/// labelled `label` and the pass's parameters for the progress line. f(state, pass, tiles).
template <class F>
void for_each_seeded_pass(const Scene& scene, std::span<const Parameter> params, const TileOptions& tiles,
                          const std::string& label, F&& f) {
  for_each_param_pass(params, [&](auto width, const ParamPass& pass, std::span<const Parameter> in_pass) {
    const SceneState<Jet<decltype(width)::value>> state =
        scene_state_seeded<Jet<decltype(width)::value>>(scene, in_pass);
    TileOptions labelled = tiles;
    labelled.label = label + params_label(in_pass);
    f(state, pass, labelled);
  });
}

/// The adjoint-pass state in Reverse: each value of `state` a leaf of `leaves` holding its partials (copied;
/// from an rvalue state, moved, so that the two do not hold them at once).
inline SceneState<Reverse> reverse_state_of(const SceneState<Sparse>& state, ReverseLeaves& leaves) {
  const ReverseLeafScope building(leaves);
  return convert_state<Reverse>(state, [](const Sparse& x) { return Reverse::from_sparse(x); });
}
inline SceneState<Reverse> reverse_state_of(SceneState<Sparse>&& state, ReverseLeaves& leaves) {
  const ReverseLeafScope building(leaves);
  return convert_state<Reverse>(state, [](Sparse& x) { return Reverse::from_sparse(std::move(x)); });
}

/// The adjoint request's one pass (docs/design.md § Adjoint gradients): f(state, target, tiles) with the θ₀
/// scene carrying every parameter of `params` in its own slot, what the pass contracts its samples with, and
/// the tile options labelled. T is the pass's scalar: Sparse (the state a SceneState<Sparse>), or Reverse,
/// whose state's values are leaves holding those Sparse partials (the leaf table lives as long as f runs,
/// and values f computes outside samples become leaves of it too).
template <class T = Sparse, class F>
decltype(auto) with_adjoint_pass(const Scene& scene, std::span<const Parameter> params, const Image& adjoint,
                                 const TileOptions& tiles, const std::string& label, F&& f) {
  TileOptions labelled = tiles;
  labelled.label = label + "adjoint of " + std::to_string(params.size()) + " parameters";
  if constexpr (is_reverse_v<T>) {
    ReverseLeaves leaves;
    const ReverseLeafScope building(leaves);
    const SceneState<Reverse> state = reverse_state_of(scene_state_seeded<Sparse>(scene, params), leaves);
    const AdjointTarget target{&adjoint, params.size(), &leaves};
    return f(state, target, labelled);
  } else {
    const SceneState<Sparse> state = scene_state_seeded<Sparse>(scene, params);
    const AdjointTarget target{&adjoint, params.size()};
    return f(state, target, labelled);
  }
}

}  // namespace vg
