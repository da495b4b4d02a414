#pragma once
// The scene at θ₀: meshes in world space, materials, emitters, camera and render settings, all in double.
// What a parameter changes is computed from this in SceneState<T> (scene_state.h).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.h"

namespace vg {

/// A heightfield's control grid (shape key "controls"): parameter <object>.height.<i>.<j> lifts every vertex
/// along `up` by θ times the bilinear hat weight of control node (i, j) at the vertex's uv, so the control
/// values are a piecewise-bilinear height offset over the uv square.
struct HeightControls {
  int nx = 0, ny = 0;  ///< control nodes per side (0: no height parameters)
  Vec3d up;            ///< world-space displacement of one unit of object-space height
};

/// A displacement map's control grid (shape key "displace": {"controls": [nx, ny], "scale": s}): parameter
/// <object>.displace.<i>.<j> moves every vertex by θ times the bilinear hat weight of control node (i, j) at
/// the vertex's uv along `direction` (its θ₀ normal times s, object units taken to world space). Vertices at
/// one position (uv seams) share the first one's uv and their summed normal, so no crack opens; on the
/// sphere, whose uv is longitude and colatitude, u wraps (node nx is node 0).
struct DisplacementControls {
  int nx = 0, ny = 0;  ///< control nodes per side (0: no displacement parameters)
  bool wrap_u = false;
  std::vector<Vec2d> uv;         ///< per vertex: where its weights are taken
  std::vector<Vec3d> direction;  ///< per vertex: world-space displacement per unit of θ · weight
  /// Per vertex: the first vertex at its position. The shading normals a displacement recomputes are summed
  /// over such a group, so that a seam (uv_sphere's, a pole) shades as one smooth surface.
  std::vector<uint32_t> weld;
};

struct Mesh {
  std::string name;              ///< the object's name in the scene file
  std::string shape;             ///< generator name, or "mesh" for a file
  std::vector<Vec3d> positions;  ///< world space
  std::vector<Vec3d> normals;    ///< per-vertex shading normals; empty: flat shading
  std::vector<Vec2d> uvs;        ///< per-vertex uv; empty: barycentric uv
  std::vector<std::array<uint32_t, 3>> triangles;
  int material = -1;  ///< index into Scene::materials; -1: black (an emitter that reflects nothing)
  int emitter = -1;   ///< index into Scene::emitters when the object emits
  Vec3d centre;       ///< centre of the bounding box: the pivot of rotate and scale parameters
  HeightControls height_controls;     ///< heightfields with "controls" only
  DisplacementControls displacement;  ///< shapes with "displace": {"controls"} only
};

enum class MaterialType { kDiffuse, kRoughConductor, kRoughDielectric };

/// The microfacet normal distribution of the rough materials (render/microfacet.h).
enum class MicrofacetDistribution { kGgx, kBeckmann };

/// A diffuse albedo texture (material key "albedo": {"texture": {"resolution": [nx, ny], "value": a}}):
/// nx × ny texels over the uv square, looked up bilinearly between texel centres (clamped at the border);
/// parameter <material>.albedo.<i>.<j> adds θ to every channel of texel j · nx + i.
struct AlbedoTexture {
  int nx = 0, ny = 0;         ///< 0: no texture (the material's albedo is uniform)
  std::vector<Color> texels;  ///< row-major, j · nx + i
};

struct Material {
  std::string name;
  MaterialType type = MaterialType::kDiffuse;
  Color albedo{0.5};      ///< diffuse (uniform; ignored where `texture` is set)
  AlbedoTexture texture;  ///< diffuse
  double roughness = 0;   ///< microfacet α (roughconductor, roughdielectric)
  Color specular{1.0};    ///< roughconductor: Fresnel reflectance at normal incidence (Schlick)
  double ior = 1.5;       ///< roughdielectric: interior / exterior index of refraction
  /// roughconductor, roughdielectric
  MicrofacetDistribution distribution = MicrofacetDistribution::kGgx;
};

enum class EmitterType { kSmoothArea, kArea, kVmfDirectional, kConstant, kPoint };

/// How a smooth area light's emission falls to zero at its border (paper §6).
enum class Falloff { kNone, kSquare, kDisk };

struct Emitter {
  std::string name;
  EmitterType type = EmitterType::kArea;
  Color radiance{
      1.0};       ///< area: radiance; constant: radiance; vmf_directional: irradiance scale; point: intensity
  int mesh = -1;  ///< area emitters: the emitting mesh
  Falloff falloff = Falloff::kNone;
  double band = 0.1;  ///< smooth_area: width of the fall-off band, as a fraction of the uv square / radius
  Vec3d direction{0, 0, 1};  ///< vmf_directional: unit direction towards the light
  double kappa = 100;        ///< vmf_directional: concentration of the angular profile
  Vec3d position;            ///< point
  // Triangle selection of area emitters, proportional to area at θ₀ (a detached discrete choice).
  std::vector<double> triangle_cdf;
  double total_area = 0;

  bool is_area() const { return type == EmitterType::kSmoothArea || type == EmitterType::kArea; }
  bool is_environment() const {
    return type == EmitterType::kVmfDirectional || type == EmitterType::kConstant;
  }
  bool is_delta() const { return type == EmitterType::kPoint; }
};

/// The pixel filter (camera key "filter"), in pixels: box (1 px wide), tent (linear to zero at radius), or
/// gaussian (truncated: g(x) − g(radius) per axis, so it also reaches zero at its radius).
enum class FilterType { kBox, kTent, kGaussian };

struct FilterSpec {
  FilterType type = FilterType::kGaussian;
  double radius = 1.5;  ///< the filter is zero from here on (box: 0.5)
  double stddev = 0.5;  ///< gaussian only
  /// "box", "tent (radius 1)", "gaussian (stddev 0.5, radius 1.5)": for messages and cache keys.
  std::string describe() const;
};

struct Camera {
  Vec3d origin{0, 0, 5}, target{0, 0, 0}, up{0, 1, 0};
  double fov_deg = 40;  ///< horizontal field of view
  int width = 64, height = 64;
  FilterSpec filter;
};

struct RenderSettings {
  int spp = 16;
  int max_depth = 2;  ///< longest path in segments: 1 = emitters seen directly, 2 = direct illumination
};

struct Scene {
  std::string path;           ///< the scene file
  uint64_t content_hash = 0;  ///< hash of the scene file and every mesh file it reads
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Emitter> emitters;
  Camera camera;
  RenderSettings render;

  int find_mesh(const std::string& name) const;
  int find_material(const std::string& name) const;
  /// find_mesh / find_material, throwing std::runtime_error "<path>: no object 'NAME'" (material) if absent.
  int require_mesh(const std::string& name) const;
  int require_material(const std::string& name) const;
  int find_emitter(const std::string& name) const;
  size_t triangle_count() const;
  /// Distinct edges over all meshes, vertices at the same position welded (a cylinder's rim counts once):
  /// the "edges" of the paper's complexity figures. Coplanar diagonals count too.
  size_t edge_count() const;
};

/// For each vertex, the lowest index of a vertex at exactly the same position (its weld representative).
std::vector<uint32_t> weld_coincident_vertices(const std::vector<Vec3d>& positions);

/// Fills triangle_cdf / total_area of every area emitter from the mesh positions.
void prepare_emitters(Scene& scene);

/// Sets the image size from "WxH" (empty: unchanged); throws std::runtime_error("--size: …", the command
/// line's spelling, which the Python module shares) on anything else or a side outside 1–8192.
void apply_size(Scene& scene, const std::string& size);

}  // namespace vg
