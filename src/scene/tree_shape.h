#pragma once
// A procedural tree for the geometric-complexity experiment (paper Fig. 10): millions of small, randomly
// oriented leaves whose edges are nearly all silhouettes, on a few branches.
#include <cstdint>

#include "scene/shapes.h"

namespace vg {

/// Branches: the trunk and kTreeLevels levels of kTreeChildren children each, breadth first.
constexpr int kTreeLevels = 3, kTreeChildren = 4, kTreeSegments = 6;
constexpr int kTreeBranches = 1 + 4 + 16 + 64;  // Σ kTreeChildren^level, level = 0..kTreeLevels
constexpr int kTreeTips = 64;                   // kTreeChildren^kTreeLevels: the branches that carry leaves
static_assert(kTreeTips == kTreeChildren * kTreeChildren * kTreeChildren);

/// z up, the trunk's foot at the origin, about 2 units tall and 1.6 wide. Every branch is an open tapered
/// tube of kTreeSegments planar side quads (2 rings of vertices, smooth radial normals); every leaf is a
/// planar rhombus 0.05 × 0.025 with its own 4 vertices and 2 triangles (normals: its face normal), centred in
/// a ball of radius 0.2 around a random point on the outer part of a tip branch, with a random orientation.
/// Triangles: 2 kTreeSegments kTreeBranches + 2 leaves; vertices: 2 kTreeSegments kTreeBranches + 4 leaves.
/// A pure function of (leaves, seed); leaf k is the same whatever the number of leaves.
ShapeData make_tree(int leaves, uint64_t seed);

}  // namespace vg
