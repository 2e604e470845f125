// Contact of rigid erodents (no LAMMPS types): the surface points of one body that are tested
// against another, and the depth and normal of a point inside a union of convex pieces (for a
// target particle and for another erodent's surface point alike).
// Pure functions, unit-tested alone (tests/test_geometry.cpp).
#ifndef EROSIM_GEOMETRY_BODY_CONTACT_H
#define EROSIM_GEOMETRY_BODY_CONTACT_H

#include "polyhedron.h"

#include <cmath>
#include <set>
#include <utility>
#include <vector>

namespace erosim {

// Points where a convex piece can first enter another body: its vertices and points along its
// edges no farther apart than `spacing`.  Two convex bodies that overlap have a vertex of one
// inside the other or an edge of one crossing a face of the other; an edge crossing is found
// once the part of the edge inside is longer than `spacing` (it then holds an edge point), so
// faces need no interior points.  In 2D (pieces extruded along z, end faces |n.z| > 0.5) only
// the in-plane outline, at z = 0.
inline std::vector<Vec3> surface_samples(const ConvexPiece &p, double spacing, bool two_d)
{
  std::vector<Vec3> out;
  std::set<std::pair<int, int>> edges;
  for (size_t f = 0; f < p.faces.size(); ++f) {
    if (two_d && std::fabs(p.planes[f].n.z) <= 0.5) continue;    // 2D: the outline of an end face
    if (two_d && p.planes[f].n.z < 0.0) continue;                 // one end face is enough
    const auto &face = p.faces[f];
    for (size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  std::set<int> corners;
  for (const auto &e : edges) {
    corners.insert(e.first);
    corners.insert(e.second);
  }
  auto flat = [two_d](Vec3 x) {
    if (two_d) x.z = 0.0;
    return x;
  };
  for (int c : corners) out.push_back(flat(p.vertices[c]));
  for (const auto &e : edges) {
    const Vec3 a = p.vertices[e.first], b = p.vertices[e.second];
    const int segments = std::max(1, static_cast<int>(std::ceil(norm(b - a) / spacing - 1e-9)));
    for (int s = 1; s < segments; ++s) out.push_back(flat(a + (static_cast<double>(s) / segments) * (b - a)));
  }
  return out;
}

// How deep a point lies inside a union of convex pieces: depth > 0 inside (the least distance
// to a face of the piece it is deepest in), with that piece and that face's outward normal, the
// way out; depth <= 0 outside (-depth: the signed distance fix erodent's target contact uses).
// In 2D the end faces are left out.
struct Penetration {
  double depth = -1e300;
  Vec3 normal;
  int piece = -1;
};

inline Penetration penetration(const std::vector<ConvexPiece> &pieces, const Vec3 &x, bool two_d)
{
  Penetration out;
  for (const auto &piece : pieces) {
    double phi = -1e300;
    int face = -1;
    for (size_t q = 0; q < piece.planes.size(); ++q) {
      const auto &pl = piece.planes[q];
      if (two_d && std::fabs(pl.n.z) > 0.5) continue;
      const double s = dot(pl.n, x) - pl.d;
      if (s > phi) {
        phi = s;
        face = static_cast<int>(q);
      }
    }
    if (face >= 0 && -phi > out.depth) {
      out.depth = -phi;
      out.normal = piece.planes[face].n;
      out.piece = static_cast<int>(&piece - pieces.data());
    }
  }
  return out;
}

}    // namespace erosim

#endif
