#include "scene/parameters.h"

#include <fnmatch.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

namespace vg {

namespace {

const char* kAxes[3] = {"x", "y", "z"};

Vec3d unit_axis(int axis) {
  Vec3d a(0.0);
  a[axis] = 1.0;
  return a;
}

// Rotation of v by angle (radians) about a coordinate axis.
template <class T>
Vec3<T> rotate_about_axis(const Vec3<T>& v, int axis, const T& angle) {
  T c = cos(angle), s = sin(angle);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  Vec3<T> r = v;
  r[i] = c * v[i] - s * v[j];
  r[j] = s * v[i] + c * v[j];
  return r;
}

}  // namespace

template <class T>
void recompute_smooth_normals(const Mesh& mesh, const std::vector<Vec3<T>>& P, std::vector<Vec3<T>>& N) {
  for (auto& n : N) n = Vec3<T>();
  const std::vector<uint32_t>& weld = mesh.displacement.weld;  // empty: every vertex on its own
  for (const auto& t : mesh.triangles) {
    const Vec3<T> n = cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]);
    for (uint32_t i : t) N[weld.empty() ? i : weld[i]] += n;
  }
  if (!weld.empty())
    for (size_t i = 0; i < N.size(); ++i) N[i] = N[weld[i]];
  for (auto& n : N) n = normalize(n);
}

namespace {

// The bilinear hat of node (node % nx, node / nx) of an nx × ny grid over the uv square at uv; with wrap_u, u
// is periodic (nx nodes over [0, 1), node nx is node 0).
double grid_hat_weight(int nx, int ny, bool wrap_u, int node, const Vec2d& uv) {
  const int ci = node % nx, cj = node / nx;
  double du = std::abs(uv.x * (wrap_u ? nx : nx - 1) - ci);
  if (wrap_u) du = std::min(du, nx - du);
  const double wu = 1 - du, wv = 1 - std::abs(uv.y * (ny - 1) - cj);
  return wu > 0 && wv > 0 ? wu * wv : 0.0;
}

// "<prefix>.<i>.<j>" for node k of a grid nx wide.
std::string grid_name(const std::string& prefix, int k, int nx) {
  return prefix + "." + std::to_string(k % nx) + "." + std::to_string(k / nx);
}

}  // namespace

double control_weight(const DisplacementControls& dc, int node, const Vec2d& uv) {
  return grid_hat_weight(dc.nx, dc.ny, dc.wrap_u, node, uv);
}

double control_weight(const HeightControls& hc, int node, const Vec2d& uv) {
  return grid_hat_weight(hc.nx, hc.ny, false, node, uv);
}

std::vector<Parameter> list_parameters(const Scene& scene) {
  std::vector<Parameter> out;
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const std::string& n = scene.meshes[m].name;
    for (int a = 0; a < 3; ++a)
      out.push_back(
          {n + ".translate." + kAxes[a], ParamKind::kObjectTranslate, int(m), a, true, "scene units"});
    for (int a = 0; a < 3; ++a)
      out.push_back({n + ".rotate." + kAxes[a], ParamKind::kObjectRotate, int(m), a, true, "degrees"});
    out.push_back({n + ".scale", ParamKind::kObjectScale, int(m), 0, true, "relative scale"});
    const HeightControls& hc = scene.meshes[m].height_controls;
    for (int k = 0; k < hc.nx * hc.ny; ++k)
      out.push_back({grid_name(n + ".height", k, hc.nx), ParamKind::kHeightControl, int(m), k, true,
                     "object-space height"});
    const DisplacementControls& dc = scene.meshes[m].displacement;
    for (int k = 0; k < dc.nx * dc.ny; ++k)
      out.push_back({grid_name(n + ".displace", k, dc.nx), ParamKind::kDisplaceControl, int(m), k, true,
                     "displacement scale"});
  }
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& mat = scene.materials[i];
    if (mat.type == MaterialType::kDiffuse) {
      out.push_back({mat.name + ".albedo", ParamKind::kAlbedo, int(i), 0, false, "albedo"});
      const AlbedoTexture& tex = mat.texture;
      for (int k = 0; k < tex.nx * tex.ny; ++k)
        out.push_back({grid_name(mat.name + ".albedo", k, tex.nx), ParamKind::kAlbedoTexel, int(i), k, false,
                       "albedo"});
    } else
      out.push_back({mat.name + ".roughness", ParamKind::kRoughness, int(i), 0, false, "microfacet alpha"});
  }
  for (size_t i = 0; i < scene.emitters.size(); ++i) {
    const Emitter& e = scene.emitters[i];
    out.push_back({e.name + ".radiance", ParamKind::kRadiance, int(i), 0, false, "relative radiance"});
    if (e.type == EmitterType::kPoint)
      for (int a = 0; a < 3; ++a)
        out.push_back({e.name + ".translate." + kAxes[a], ParamKind::kEmitterTranslate, int(i), a, true,
                       "scene units"});
  }
  for (int a = 0; a < 3; ++a)
    out.push_back({std::string("camera.translate.") + kAxes[a], ParamKind::kCameraTranslate, -1, a, true,
                   "scene units"});
  return out;
}

Parameter find_parameter(const Scene& scene, const std::string& name) {
  auto all = list_parameters(scene);
  std::string similar;
  const std::string prefix = name.substr(0, name.find('.'));
  for (const auto& p : all) {
    if (p.name == name) return p;
    if (p.name.rfind(prefix + ".", 0) == 0) similar += (similar.empty() ? "" : ", ") + p.name;
  }
  throw std::runtime_error(scene.path + ": unknown parameter '" + name + "'" +
                           (similar.empty() ? std::string(" (see 'visgrad params SCENE')")
                                            : " (this scene has: " + similar + ")"));
}

std::vector<Parameter> find_parameters(const Scene& scene, const std::string& list) {
  const std::vector<Parameter> all = list_parameters(scene);
  std::unordered_map<std::string_view, size_t> index;  // a plain name's parameter, without a scan of all
  for (size_t i = 0; i < all.size(); ++i) index.emplace(all[i].name, i);
  std::vector<Parameter> out;
  std::vector<std::string> chosen_by(all.size());  // the item that selected each parameter
  size_t start = 0;
  bool any_item = false;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, comma - start);
    start = comma + 1;
    if (item.empty()) continue;
    any_item = true;
    // A plain name matches itself; a glob (`*`, `?`, `[…]`) whatever fnmatch says.
    const bool glob = item.find_first_of("*?[") != std::string::npos;
    bool matched = false;
    const auto named = index.find(item);
    const size_t first = glob ? 0 : (named == index.end() ? all.size() : named->second);
    const size_t last = glob ? all.size() : std::min(all.size(), first + 1);
    for (size_t i = first; i < last; ++i) {
      if (glob && fnmatch(item.c_str(), all[i].name.c_str(), 0) != 0) continue;
      matched = true;
      if (!chosen_by[i].empty())
        throw std::runtime_error("--param: " + all[i].name + " is selected twice (by '" + chosen_by[i] +
                                 "' and '" + item + "')");
      chosen_by[i] = item;
      out.push_back(all[i]);
    }
    if (!matched && !glob) find_parameter(scene, item);  // throws its message, with similar names
    if (!matched)
      throw std::runtime_error(scene.path + ": --param '" + item +
                               "' matches no parameter (see 'visgrad params SCENE')");
  }
  if (!any_item) throw std::runtime_error("--param: no parameter given");
  return out;
}

namespace {

// Whether p moves vertices within its mesh, so that the mesh's shading normals must be recomputed.
bool reshapes_mesh(const Parameter& p) {
  return p.kind == ParamKind::kHeightControl || p.kind == ParamKind::kDisplaceControl;
}

void recompute_normals_of(const Scene& scene, int mesh, auto& s) {
  if (!s.normals[mesh].empty())
    recompute_smooth_normals(scene.meshes[mesh], s.positions[mesh], s.normals[mesh]);
}

// apply_parameter without the normals' recomputation.
template <class T>
void move_by(const Scene& scene, const Parameter& p, const T& theta, SceneState<T>& s) {
  switch (p.kind) {
    case ParamKind::kObjectTranslate: {
      Vec3<T> offset = Vec3<T>(unit_axis(p.axis)) * theta;
      for (auto& v : s.positions[p.target]) v += offset;
      break;
    }
    case ParamKind::kObjectRotate: {
      const Vec3<T> c(scene.meshes[p.target].centre);
      const T angle = theta * T(kPi / 180.0);
      for (auto& v : s.positions[p.target]) v = c + rotate_about_axis(v - c, p.axis, angle);
      for (auto& n : s.normals[p.target]) n = rotate_about_axis(n, p.axis, angle);
      break;
    }
    case ParamKind::kObjectScale: {
      const Vec3<T> c(scene.meshes[p.target].centre);
      const T factor = T(1.0) + theta;
      for (auto& v : s.positions[p.target]) v = c + (v - c) * factor;
      break;
    }
    case ParamKind::kAlbedo:  // the uniform albedo, or every texel of a texture
      s.materials[p.target].albedo += Vec3<T>(theta);
      for (Vec3<T>& t : s.materials[p.target].texels) t += Vec3<T>(theta);
      break;
    case ParamKind::kAlbedoTexel:
      s.materials[p.target].texels[p.axis] += Vec3<T>(theta);
      break;
    case ParamKind::kRoughness:
      s.materials[p.target].roughness += theta;
      break;
    case ParamKind::kRadiance:
      s.emitters[p.target].radiance *= (T(1.0) + theta);
      break;
    case ParamKind::kEmitterTranslate:
      s.emitters[p.target].position += Vec3<T>(unit_axis(p.axis)) * theta;
      break;
    case ParamKind::kCameraTranslate:
      s.camera.origin += Vec3<T>(unit_axis(p.axis)) * theta;
      break;
    case ParamKind::kHeightControl: {
      const Mesh& mesh = scene.meshes[p.target];
      const Vec3<T> up(mesh.height_controls.up);
      for (size_t v = 0; v < mesh.positions.size(); ++v)
        if (const double w = control_weight(mesh.height_controls, p.axis, mesh.uvs[v]); w > 0)
          s.positions[p.target][v] += up * (theta * w);
      break;
    }
    case ParamKind::kDisplaceControl: {
      const Mesh& mesh = scene.meshes[p.target];
      const DisplacementControls& dc = mesh.displacement;
      for (size_t v = 0; v < mesh.positions.size(); ++v)
        if (const double w = control_weight(dc, p.axis, dc.uv[v]); w > 0)
          s.positions[p.target][v] += Vec3<T>(dc.direction[v]) * (theta * w);
      break;
    }
  }
}

}  // namespace

// The nodes of an nx × ny grid whose bilinear hat (grid_hat_weight) can be non-zero at uv: at most 2 × 2.
static std::array<int, 4> nodes_near(int nx, int ny, bool wrap_u, const Vec2d& uv, int& count) {
  const double su = wrap_u ? nx : nx - 1, sv = ny - 1;
  const int i0 = int(std::floor(uv.x * su)), j0 = int(std::floor(uv.y * sv));
  std::array<int, 4> out{};
  count = 0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      int i = i0 + di;
      const int j = j0 + dj;
      if (wrap_u) i = ((i % nx) + nx) % nx;
      if (i < 0 || i >= nx || j < 0 || j >= ny) continue;
      out[count++] = j * nx + i;
    }
  return out;
}

// Adds to mesh's positions P the moves of some controls of its height or displacement grid, given as
// (node, key) pairs with value_of(key) the control's θ: each vertex gets, for the listed nodes whose weight
// there is non-zero, in key order, what move_by would add. With keys the parameters' indices, that is the
// same sums in the same order as move_by over the parameters one by one, in one pass over the mesh instead
// of one per control (4,096 for a 64 × 64 map).
template <class T, class ValueOf>
void add_control_moves(const Mesh& mesh, const std::vector<std::pair<int, int>>& controls, ValueOf&& value_of,
                       std::vector<Vec3<T>>& P) {
  const bool height = mesh.height_controls.nx > 0;
  const DisplacementControls& dc = mesh.displacement;
  const int nx = height ? mesh.height_controls.nx : dc.nx, ny = height ? mesh.height_controls.ny : dc.ny;
  std::vector<std::vector<int>> keys(size_t(nx) * ny);  // per node, the keys that move it
  for (const auto& [node, key] : controls) keys[size_t(node)].push_back(key);
  std::vector<std::pair<int, double>> moves;  // (key, weight) at one vertex
  for (size_t v = 0; v < P.size(); ++v) {
    const Vec2d& uv = height ? mesh.uvs[v] : dc.uv[v];
    int count = 0;
    const std::array<int, 4> nodes = nodes_near(nx, ny, !height && dc.wrap_u, uv, count);
    moves.clear();
    for (int i = 0; i < count; ++i) {
      if (keys[size_t(nodes[i])].empty()) continue;
      const double w =
          height ? control_weight(mesh.height_controls, nodes[i], uv) : control_weight(dc, nodes[i], uv);
      if (w > 0)
        for (int key : keys[size_t(nodes[i])]) moves.push_back({key, w});
    }
    std::sort(moves.begin(), moves.end());
    const Vec3<T> dir(height ? mesh.height_controls.up : dc.direction[v]);
    for (const auto& [key, w] : moves) P[v] += dir * (value_of(key) * w);
  }
}

// The grid controls among params, value_of(i) the value of params[i]: moved in one pass over each mesh they
// reshape (add_control_moves), not one per control, whose normals are then recomputed once, not once per
// control (a 16-wide pass over a displacement map would recompute them in 16-wide Jets 16 times).
template <class T, class ValueOf>
void move_grid_controls(const Scene& scene, std::span<const Parameter> params, ValueOf&& value_of,
                        SceneState<T>& s) {
  std::vector<std::vector<std::pair<int, int>>> controls(scene.meshes.size());  // per mesh: (node, index)
  for (size_t i = 0; i < params.size(); ++i)
    if (reshapes_mesh(params[i])) controls[params[i].target].push_back({params[i].axis, int(i)});
  for (size_t m = 0; m < controls.size(); ++m)
    if (!controls[m].empty()) {
      add_control_moves(scene.meshes[m], controls[m], value_of, s.positions[m]);
      recompute_normals_of(scene, int(m), s);
    }
}

template <class T>
void apply_parameter(const Scene& scene, const Parameter& p, const T& theta, SceneState<T>& s) {
  move_by(scene, p, theta, s);
  if (reshapes_mesh(p)) recompute_normals_of(scene, p.target, s);
}

template <class T>
void seed_parameters(const Scene& scene, std::span<const Parameter> params, SceneState<T>& s) {
  if (!is_sparse_v<T> && int(params.size()) > derivative_count<T>::value)
    throw std::logic_error("seed_parameters: more parameters than derivative components");
  for (size_t k = 0; k < params.size(); ++k)
    if (!reshapes_mesh(params[k])) move_by(scene, params[k], seed_variable<T>(0.0, int(k)), s);
  move_grid_controls(
      scene, params, [](int k) { return seed_variable<T>(0.0, k); }, s);
}

namespace {
// The order apply_parameters applies parameters in: shape, then rotation, scale and the rest, then
// translation. (Materials, emitters and the camera do not interact with the meshes: any stage would do.)
int stage_of(const Parameter& p) {
  if (reshapes_mesh(p)) return 0;
  return p.kind == ParamKind::kObjectTranslate ? 2 : 1;
}
}  // namespace

void apply_parameters(const Scene& scene, std::span<const Parameter> params, std::span<const double> x,
                      SceneState<double>& s) {
  if (params.size() != x.size()) throw std::invalid_argument("apply_parameters: one value per parameter");
  move_grid_controls(
      scene, params, [&](int i) { return x[size_t(i)]; }, s);
  for (int stage = 1; stage < 3; ++stage)
    for (size_t i = 0; i < params.size(); ++i)
      if (stage_of(params[i]) == stage) move_by(scene, params[i], x[i], s);
}

template void recompute_smooth_normals<double>(const Mesh&, const std::vector<Vec3d>&, std::vector<Vec3d>&);

template void apply_parameter<double>(const Scene&, const Parameter&, const double&, SceneState<double>&);
template void apply_parameter<Jet<1>>(const Scene&, const Parameter&, const Jet<1>&, SceneState<Jet<1>>&);
template void apply_parameter<Jet<4>>(const Scene&, const Parameter&, const Jet<4>&, SceneState<Jet<4>>&);
template void apply_parameter<Jet<16>>(const Scene&, const Parameter&, const Jet<16>&, SceneState<Jet<16>>&);

template void seed_parameters<Jet<1>>(const Scene&, std::span<const Parameter>, SceneState<Jet<1>>&);
template void seed_parameters<Jet<4>>(const Scene&, std::span<const Parameter>, SceneState<Jet<4>>&);
template void apply_parameter<Sparse>(const Scene&, const Parameter&, const Sparse&, SceneState<Sparse>&);
template void seed_parameters<Sparse>(const Scene&, std::span<const Parameter>, SceneState<Sparse>&);
template void seed_parameters<Jet<16>>(const Scene&, std::span<const Parameter>, SceneState<Jet<16>>&);

}  // namespace vg
