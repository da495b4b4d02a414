#pragma once
// The edge hierarchy for secondary edge sampling: a bounding-volume hierarchy over all candidate edges, built
// over a Hilbert order of their midpoints (CGAL spatial sorting) with CGAL bounding boxes. Each node bounds
// its edges' positions, the cone of their face normals and their total length, so that a shading point can
// skip nodes that cannot hold a discontinuity it sees (every face towards it, or every face away, or all
// below its surface) and weigh the others by length / distance². Sampling descends stochastically; the
// probability of the edge reached is known exactly, so the estimator stays unbiased, and the cost grows with
// log(#edges).
#include <CGAL/Bbox_3.h>

#include <vector>

#include "estimators/edge/edge_set.h"

namespace vg {

class EdgeTree {
 public:
  EdgeTree(const Scene& scene, const EdgeSet& set);

  struct Pick {
    int edge = -1;   ///< index into EdgeSet::edges, or −1: every remaining node was culled
    double pdf = 0;  ///< probability of having picked it
  };
  /// Descends from the root with random numbers drawn from u (one per level, re-used by rescaling).
  /// `above`: with it, nodes entirely below the plane through x with that normal are culled; with `cosine`
  /// too (a diffuse surface), nodes and edges are weighed by a bound of cos θ about that normal.
  Pick sample(const Vec3d& x, const Vec3d* above, double u, bool cosine = false) const;
  /// The probability that sample(x, above, ·, cosine) returns edge e.
  double pdf(const Vec3d& x, const Vec3d* above, int e, bool cosine = false) const;

  size_t node_count() const { return nodes_.size(); }
  int depth() const { return depth_; }

 private:
  struct Node {
    CGAL::Bbox_3 box;
    Vec3d centre, half_extent;            ///< of the box, and its diagonal's length: importance() reads
    double diagonal = 0;                  ///< them for every node it visits
    Vec3d axis;                           ///< normal cone: unit axis …
    double half_angle = 0;                ///< … and half-angle (radians); ≥ π: any direction
    double cos_half = 1, sin_half = 0;    ///< of half_angle (importance() bounds without trigonometry)
    double offset_lo = 0, offset_hi = 0;  ///< range of n · (v − box centre) over the faces' planes
    double length = 0;                    ///< Σ edge lengths
    int edges = 0;                        ///< how many edges lie below
    bool has_boundary = false, has_crease = false, several_meshes = false;
    int left = -1, right = -1, parent = -1;
    int first = 0, count = 0;  ///< leaves: a bucket of edges order_[first, first + count)
  };
  static constexpr int kBucket = 8;  ///< edges per leaf, chosen among exactly by arc length
  int build(int begin, int end, int parent, int level);
  void bound(Node& node, int begin, int end) const;  ///< box, cone, offsets, length of order_[begin, end)
  // Importances found within one sample() or pdf() call, with a leaf's arcs: a descent through nodes of
  // several meshes asks for the same subtrees level after level (such a node's importance is its
  // children's sum), and the leaf it ends in was already evaluated as its parent's child.
  struct Memo {
    struct Entry {
      int node;
      double value;
      double arcs[kBucket];  ///< leaves only
    };
    static constexpr int kCapacity = 32;
    Entry entries[kCapacity];
    int size = 0;
    const Entry* find(int node) const {
      for (int i = 0; i < size; ++i)
        if (entries[i].node == node) return &entries[i];
      return nullptr;
    }
    Entry* add(int node) { return size < kCapacity ? &(entries[size++] = Entry{node, 0, {}}) : nullptr; }
  };
  double importance(const Node& n, const Vec3d& x, const Vec3d* above, bool cosine, Memo& memo) const;
  /// The (weighted) arcs of leaf `id`'s bucket and their total, from the memo when it holds them.
  double leaf_arcs(int id, const Vec3d& x, const Vec3d* above, bool cosine, const Memo& memo,
                   double* arcs) const;

  const Scene& scene_;
  const EdgeSet& set_;
  // Within a leaf: (weighted) arc lengths of the bucket's edges that are discontinuities seen from x (0 for
  // the others).
  double bucket_arcs(const Node& leaf, const Vec3d& x, const Vec3d* above, bool cosine, double* arcs) const;

  std::vector<Node> nodes_;
  std::vector<int> order_;    ///< edges in Hilbert order; leaves hold ranges of it
  std::vector<int> leaf_of_;  ///< edge → leaf node
  int depth_ = 0;
};

}  // namespace vg
