// Contact of rigid erodents (no LAMMPS types): the surface points of one body that are tested
// against another, and the depth and normal of a point inside a union of convex pieces (for a
// target particle and for another erodent's surface point alike).
// Pure functions, unit-tested alone (tests/test_geometry.cpp).
#ifndef EROSIM_GEOMETRY_BODY_CONTACT_H
#define EROSIM_GEOMETRY_BODY_CONTACT_H

#include "polyhedron.h"

#include <algorithm>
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

// The target contact of a union of convex pieces, piece by piece, as a clump of DEM spheres
// contacts: every piece whose plane distance phi at x is below the contact radius rc pushes
// with its own spring, k (rc - phi) along its own contact normal, and the potentials add.  One
// distance for the whole union (the least over its pieces) would switch pieces where two are
// equally near, turning the force by the angle between their faces in one step; in a notch
// between pieces, and along the face they share inside, that switch is a trough of the
// potential where a target particle is held and pushed back and forth every step, and the
// explicit step then creates energy at a rate that does not fall with the step (2.5 % within
// 0.2 us of contact for a two-piece alumina particle at 10 um).  Summed, each term is smooth
// wherever its own piece's is, the shared face is a smooth valley (k (rc^2 + u^2) at distance
// u from it), and a particle in a notch feels both faces, as a sphere touching both would; the
// price is up to twice the stiffness within rc of the line where two pieces' outer faces meet.
struct PieceContact {
  int piece = -1;
  double phi = 0.0;    // plane distance to the piece (< 0 inside it)
  Vec3 normal;         // its outward contact normal, the gradient of phi
};

// Calls f(const PieceContact &) for every piece within rc of x (phi < rc); the normals are
// contact_normal's (tie tolerance tol).  exact: outside a piece phi is the Euclidean distance
// to it (surface_distance) instead of its plane distance, which reaches farther beyond sharp
// edges and vertices.  Returns how many.
template <class F>
inline int for_each_piece_contact(const std::vector<ConvexPiece> &pieces, const Vec3 &x, double rc, double tol,
                                  bool two_d, bool exact, F &&f)
{
  int n = 0;
  for (size_t k = 0; k < pieces.size(); ++k) {
    const auto &piece = pieces[k];
    const double phi = largest_plane_distance(piece, x, two_d);
    if (!(phi < rc)) continue;    // the Euclidean distance is never less than the plane distance
    PieceContact c;
    c.piece = static_cast<int>(k);
    if (exact && phi > 0.0) {
      const SurfaceDistance sd = distance_from_outside(piece, x, two_d);
      if (!(sd.value < rc)) continue;
      c.phi = sd.value;
      c.normal = sd.normal;
    } else {
      c.phi = phi;
      c.normal = contact_normal(piece, x, phi, tol, two_d);
    }
    f(static_cast<const PieceContact &>(c));
    ++n;
  }
  return n;
}

// The contact potential of a point at x: the sum over pieces of k (rc - phi)^2 / 2, phi < rc.
inline double contact_potential(const std::vector<ConvexPiece> &pieces, const Vec3 &x, double rc, double k,
                                bool two_d, bool exact = false)
{
  double u = 0.0;
  for_each_piece_contact(pieces, x, rc, 0.0, two_d, exact,
                         [&](const PieceContact &c) { u += 0.5 * k * (rc - c.phi) * (rc - c.phi); });
  return u;
}

// The force of that potential on the point: the sum of k (rc - phi) n.
inline Vec3 contact_force(const std::vector<ConvexPiece> &pieces, const Vec3 &x, double rc, double k, double tol,
                          bool two_d, bool exact = false)
{
  Vec3 f;
  for_each_piece_contact(pieces, x, rc, tol, two_d, exact,
                         [&](const PieceContact &c) { f = f + (k * (rc - c.phi)) * c.normal; });
  return f;
}

}    // namespace erosim

#endif
