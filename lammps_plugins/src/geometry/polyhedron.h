// Polyhedral erodent geometry (no LAMMPS types): convex pieces, their checks, exact mass
// properties, the signed distance used for contact, and builders for simple shapes.
#ifndef EROSIM_GEOMETRY_POLYHEDRON_H
#define EROSIM_GEOMETRY_POLYHEDRON_H

#include "quaternion.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace erosim {

struct Plane {
  Vec3 n;          // outward unit normal
  double d = 0.0;  // n . x = d on the face
};

// A closed convex polyhedron: vertices and faces (vertex indices counter-clockwise seen from
// outside), and the face planes derived from them.
struct ConvexPiece {
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
  std::vector<Plane> planes;
};

struct MassProperties {
  double volume = 0.0;
  Vec3 centroid;
  double inertia[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};    // per unit density, about the centroid
};

inline std::string fmt_num(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Newell normal of a (possibly non-triangular) face, not normalised: twice its vector area.
inline Vec3 face_area_vector(const ConvexPiece &p, const std::vector<int> &f)
{
  Vec3 n;
  for (size_t k = 0; k < f.size(); ++k) {
    const Vec3 &a = p.vertices[f[k]], &b = p.vertices[f[(k + 1) % f.size()]];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

// Exact volume, centroid and inertia (per unit density) by the divergence theorem over a fan
// triangulation of every face (tetrahedra from the origin).
inline void accumulate_moments(const ConvexPiece &p, double &vol, Vec3 &first, double second[3][3])
{
  for (const auto &f : p.faces)
    for (size_t k = 1; k + 1 < f.size(); ++k) {
      const Vec3 &a = p.vertices[f[0]], &b = p.vertices[f[k]], &c = p.vertices[f[k + 1]];
      const double v = dot(a, cross(b, c)) / 6.0;
      vol += v;
      first = first + (v / 4.0) * (a + b + c);
      const Vec3 s = a + b + c;
      const double pa[3] = {a.x, a.y, a.z}, pb[3] = {b.x, b.y, b.z}, pc[3] = {c.x, c.y, c.z},
                   ps[3] = {s.x, s.y, s.z};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          second[i][j] += v / 20.0 * (pa[i] * pa[j] + pb[i] * pb[j] + pc[i] * pc[j] + ps[i] * ps[j]);
    }
}

inline MassProperties mass_properties(const std::vector<ConvexPiece> &pieces)
{
  double vol = 0.0, second[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  Vec3 first;
  for (const auto &p : pieces) accumulate_moments(p, vol, first, second);
  MassProperties m;
  m.volume = vol;
  if (vol == 0.0) return m;
  m.centroid = (1.0 / vol) * first;
  const double c[3] = {m.centroid.x, m.centroid.y, m.centroid.z};
  double cov[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cov[i][j] = second[i][j] - vol * c[i] * c[j];
  const double tr = cov[0][0] + cov[1][1] + cov[2][2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.inertia[i][j] = (i == j ? tr : 0.0) - cov[i][j];
  return m;
}

// Checks one piece and fills its planes.  Returns "" or the fault, e.g. "piece 2: open mesh ...".
inline std::string check_and_build_planes(ConvexPiece &p, const std::string &where)
{
  if (p.vertices.size() < 4) return where + ": needs at least 4 vertices, has " + std::to_string(p.vertices.size());
  if (p.faces.size() < 4) return where + ": needs at least 4 faces, has " + std::to_string(p.faces.size());
  for (const auto &v : p.vertices)
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return where + ": non-finite vertex coordinate";
  // every directed edge once, every undirected edge twice, in opposite senses: closed, oriented
  std::map<std::pair<int, int>, int> edges;
  for (size_t fi = 0; fi < p.faces.size(); ++fi) {
    const auto &f = p.faces[fi];
    if (f.size() < 3) return where + ": face " + std::to_string(fi) + " has fewer than 3 vertices";
    for (size_t k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      if (a < 0 || b < 0 || a >= static_cast<int>(p.vertices.size()) || b >= static_cast<int>(p.vertices.size()))
        return where + ": face " + std::to_string(fi) + " refers to vertex " + std::to_string(a < 0 || a >= static_cast<int>(p.vertices.size()) ? a : b) +
            ", allowed 0.." + std::to_string(p.vertices.size() - 1);
      if (a == b) return where + ": face " + std::to_string(fi) + " repeats vertex " + std::to_string(a);
      if (++edges[{a, b}] > 1)
        return where + ": edge " + std::to_string(a) + "-" + std::to_string(b) +
            " is used twice in the same direction (faces inconsistently oriented or duplicated)";
    }
  }
  for (const auto &e : edges)
    if (!edges.count({e.first.second, e.first.first}))
      return where + ": open mesh, edge " + std::to_string(e.first.first) + "-" + std::to_string(e.first.second) +
          " belongs to one face only";
  double vol = 0.0, second[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  Vec3 first;
  accumulate_moments(p, vol, first, second);
  double extent = 0.0;
  for (const auto &v : p.vertices) extent = std::max(extent, norm(v - p.vertices[0]));
  if (!(extent > 0.0) || std::fabs(vol) <= 1e-12 * extent * extent * extent)
    return where + ": zero volume (degenerate, flat or collapsed piece)";
  if (vol < 0.0) return where + ": inside-out (faces must be counter-clockwise seen from outside)";
  p.planes.clear();
  const double tol = 1e-9 * extent;
  for (size_t fi = 0; fi < p.faces.size(); ++fi) {
    const auto &f = p.faces[fi];
    Vec3 n = face_area_vector(p, f);
    const double len = norm(n);
    if (!(len > 1e-14 * extent * extent)) return where + ": face " + std::to_string(fi) + " has zero area";
    n = (1.0 / len) * n;
    double d = 0.0;
    for (int k : f) d += dot(n, p.vertices[k]);
    d /= f.size();
    for (int k : f)
      if (std::fabs(dot(n, p.vertices[k]) - d) > 1e-6 * extent)
        return where + ": face " + std::to_string(fi) + " is not planar";
    for (size_t k = 0; k < p.vertices.size(); ++k)
      if (dot(n, p.vertices[k]) - d > tol + 1e-7 * extent)
        return where + ": not convex, vertex " + std::to_string(k) + " lies outside the plane of face " +
            std::to_string(fi) + " (split concave shapes into convex pieces)";
    p.planes.push_back({n, d});
  }
  return "";
}

// Signed distance-like function of a point to a convex piece: max over face planes of n.x - d.
// Exact inside (depth to the nearest face, negative); outside it equals the distance to the
// polyhedron whose faces are pushed out, so an offset contact surface keeps sharp edges.
// 'face' receives the maximising plane.
inline double plane_distance(const ConvexPiece &p, const Vec3 &x, int &face)
{
  double best = -1e300;
  face = 0;
  for (size_t k = 0; k < p.planes.size(); ++k) {
    const double s = dot(p.planes[k].n, x) - p.planes[k].d;
    if (s > best) {
      best = s;
      face = static_cast<int>(k);
    }
  }
  return best;
}

// Outward contact normal at x, whose plane_distance is `value`: the normal of the maximising
// plane, or where several planes reach `value` within `tol` (x on the diagonal of a grown edge
// or corner) the normalised sum of theirs, so that mirror-image points get mirror-image normals
// whatever the rounding.  skip_z_faces: leave out planes with |n.z| > 0.5 (2D prism end faces).
inline Vec3 contact_normal(const ConvexPiece &p, const Vec3 &x, double value, double tol, bool skip_z_faces)
{
  Vec3 sum;
  for (const auto &pl : p.planes) {
    if (skip_z_faces && std::fabs(pl.n.z) > 0.5) continue;
    if (dot(pl.n, x) - pl.d >= value - tol) sum = sum + pl.n;
  }
  const double len = norm(sum);
  return len > 0.0 ? (1.0 / len) * sum : sum;
}

// A signed distance to a convex piece and its outward unit normal (surface_distance).
struct SurfaceDistance {
  double value = 0.0;
  Vec3 normal;
};

// plane_distance leaving out, with skip_z_faces, the planes with |n.z| > 0.5 (2D prisms).
inline double largest_plane_distance(const ConvexPiece &p, const Vec3 &x, bool skip_z_faces)
{
  double phi = -1e300;
  for (const auto &pl : p.planes) {
    if (skip_z_faces && std::fabs(pl.n.z) > 0.5) continue;
    phi = std::max(phi, dot(pl.n, x) - pl.d);
  }
  return phi;
}

// The outside part of surface_distance, for x whose largest plane distance is > 0.
inline SurfaceDistance distance_from_outside(const ConvexPiece &p, const Vec3 &x, bool skip_z_faces)
{
  SurfaceDistance out;
  double best2 = 1e300;
  Vec3 closest;
  for (size_t fi = 0; fi < p.faces.size(); ++fi) {
    const Plane &pl = p.planes[fi];
    if (skip_z_faces && std::fabs(pl.n.z) > 0.5) continue;
    const double s = dot(pl.n, x) - pl.d;
    if (s <= 0.0) continue;
    const auto &f = p.faces[fi];
    const Vec3 y = x - s * pl.n;    // the projection onto the face plane
    bool inside = true;
    for (size_t k = 0; k < f.size() && inside; ++k) {
      const Vec3 &a = p.vertices[f[k]], &b = p.vertices[f[(k + 1) % f.size()]];
      if (dot(cross(b - a, y - a), pl.n) < 0.0) inside = false;
    }
    if (inside) {
      if (s * s < best2) {
        best2 = s * s;
        closest = y;
      }
      continue;
    }
    for (size_t k = 0; k < f.size(); ++k) {
      const Vec3 &a = p.vertices[f[k]], &b = p.vertices[f[(k + 1) % f.size()]];
      const Vec3 ab = b - a;
      const double t = std::min(1.0, std::max(0.0, dot(x - a, ab) / dot(ab, ab)));
      const Vec3 c = a + t * ab;
      const double d2 = dot(x - c, x - c);
      if (d2 < best2) {
        best2 = d2;
        closest = c;
      }
    }
  }
  out.value = std::sqrt(best2);
  out.normal = (1.0 / out.value) * (x - closest);
  return out;
}

// Signed distance of x to the surface of a convex piece and its gradient, the outward unit
// normal: inside, the plane distance (exact there: the depth below the nearest face); outside,
// the Euclidean distance to the closest point of the piece, which lies on a face facing x (its
// plane distance > 0), inside that face or on its boundary.  Outside it is smooth (C1), so a
// sphere of radius r touches the piece where the distance is r, at edges and vertices too,
// where the plane distance falls short of it by up to r (1 / sin(a/2) - 1) at an angle a.
// skip_z_faces: leave out planes with |n.z| > 0.5 (2D prisms, points in the mid-plane).
// tol: the tie tolerance of contact_normal inside.
inline SurfaceDistance surface_distance(const ConvexPiece &p, const Vec3 &x, double tol, bool skip_z_faces)
{
  const double phi = largest_plane_distance(p, x, skip_z_faces);
  if (phi > 0.0) return distance_from_outside(p, x, skip_z_faces);
  SurfaceDistance out;
  out.value = phi;
  out.normal = contact_normal(p, x, phi, tol, skip_z_faces);
  return out;
}

// Radius about the origin of the region in which plane_distance(p, x) < offset: the piece with
// every face plane pushed out by `offset`, whose vertices lie beyond the piece's own by up to
// offset / sin(half the edge or vertex angle) at sharp edges, so the bounding radius plus the
// offset does not contain it.  Brute force over plane triples (the small face counts of erodents).
inline double offset_radius(const ConvexPiece &p, double offset)
{
  const size_t m = p.planes.size();
  double scale = offset;
  for (const auto &pl : p.planes) scale = std::max(scale, std::fabs(pl.d));
  const double tol = 1e-9 * scale;
  double best = 0.0;
  for (size_t a = 0; a < m; ++a)
    for (size_t b = a + 1; b < m; ++b)
      for (size_t c = b + 1; c < m; ++c) {
        const Vec3 &na = p.planes[a].n, &nb = p.planes[b].n, &nc = p.planes[c].n;
        const Vec3 bc = cross(nb, nc);
        const double det = dot(na, bc);
        if (std::fabs(det) < 1e-9) continue;    // two of the planes (nearly) parallel: no vertex
        // Cramer's rule for n_a.x = d_a + offset, n_b.x = ..., n_c.x = ...
        const Vec3 x = (1.0 / det) * ((p.planes[a].d + offset) * bc + (p.planes[b].d + offset) * cross(nc, na) +
                                      (p.planes[c].d + offset) * cross(na, nb));
        bool vertex = true;
        for (const auto &pl : p.planes)
          if (dot(pl.n, x) - pl.d > offset + tol) {
            vertex = false;
            break;
          }
        if (vertex) best = std::max(best, norm(x));
      }
  return best;
}

// Convex hull of a point set (brute force over triples, for the small vertex counts of
// erodents); faces come out counter-clockwise seen from outside.  Returns "" or the fault.
inline std::string convex_hull(const std::vector<Vec3> &pts, ConvexPiece &out)
{
  const int n = static_cast<int>(pts.size());
  if (n < 4) return "a convex polyhedron needs at least 4 vertices";
  if (n > 200) return "convex hull of more than 200 vertices: give faces explicitly";
  double extent = 0.0;
  for (const auto &v : pts) extent = std::max(extent, norm(v - pts[0]));
  const double tol = 1e-9 * extent;
  std::vector<Plane> planes;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        Vec3 nn = cross(pts[j] - pts[i], pts[k] - pts[i]);
        const double len = norm(nn);
        if (len <= 1e-12 * extent * extent) continue;
        nn = (1.0 / len) * nn;
        double d = dot(nn, pts[i]);
        int above = 0, below = 0;
        for (int m = 0; m < n; ++m) {
          const double s = dot(nn, pts[m]) - d;
          if (s > tol) ++above;
          if (s < -tol) ++below;
        }
        if (above && below) continue;
        if (above) {
          nn = -1.0 * nn;
          d = -d;
        }
        bool dup = false;
        for (const auto &pl : planes)
          if (dot(pl.n, nn) > 1.0 - 1e-9 && std::fabs(pl.d - d) < tol) dup = true;
        if (!dup) planes.push_back({nn, d});
      }
  if (planes.size() < 4) return "the vertices are coplanar or degenerate (zero volume)";
  out = ConvexPiece();
  std::vector<int> index(n, -1);    // input point -> hull vertex
  for (const auto &pl : planes) {
    std::vector<int> on;
    Vec3 c;
    for (int m = 0; m < n; ++m)
      if (std::fabs(dot(pl.n, pts[m]) - pl.d) <= tol) on.push_back(m);
    for (int m : on) c = c + pts[m];
    c = (1.0 / on.size()) * c;
    // the face's corners, counter-clockwise about the outward normal: the 2D convex hull
    // (monotone chain) of the points in its plane, so that a point inside the face or on one of
    // its edges (a repeated point, the reflex corner of a concave outline) is no corner
    Vec3 u;
    for (int m : on)
      if (norm(pts[m] - c) > norm(u)) u = pts[m] - c;
    u = (1.0 / norm(u)) * u;
    const Vec3 w = cross(pl.n, u);
    std::sort(on.begin(), on.end(), [&](int a, int b) {
      const double ua = dot(pts[a] - c, u), ub = dot(pts[b] - c, u);
      return ua != ub ? ua < ub : dot(pts[a] - c, w) < dot(pts[b] - c, w);
    });
    auto turn = [&](int o, int a, int b) {    // > tol: a left turn o -> a -> b
      return dot(cross(pts[a] - pts[o], pts[b] - pts[o]), pl.n) / std::max(norm(pts[b] - pts[o]), tol);
    };
    std::vector<int> ring;
    for (int pass = 0; pass < 2; ++pass) {
      const size_t start = ring.size();
      for (size_t q = 0; q < on.size(); ++q) {
        const int m = pass == 0 ? on[q] : on[on.size() - 1 - q];
        while (ring.size() >= start + 2 && turn(ring[ring.size() - 2], ring.back(), m) <= tol) ring.pop_back();
        ring.push_back(m);
      }
      ring.pop_back();    // the last of each chain starts the other
    }
    if (ring.size() < 3) return "the vertices are coplanar or degenerate (zero volume)";
    std::vector<int> face;
    for (int m : ring) {
      if (index[m] < 0) {
        index[m] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(pts[m]);
      }
      face.push_back(index[m]);
    }
    out.faces.push_back(face);
  }
  return "";
}

// Prism over a convex polygon outline (counter-clockwise in x-y), extruded over z in [-t/2, t/2].
inline ConvexPiece prism(const std::vector<std::pair<double, double>> &outline, double thickness)
{
  ConvexPiece p;
  const int m = static_cast<int>(outline.size());
  for (const auto &v : outline) p.vertices.push_back({v.first, v.second, -0.5 * thickness});
  for (const auto &v : outline) p.vertices.push_back({v.first, v.second, 0.5 * thickness});
  std::vector<int> bottom, top;
  for (int k = m - 1; k >= 0; --k) bottom.push_back(k);
  for (int k = 0; k < m; ++k) top.push_back(m + k);
  p.faces.push_back(bottom);
  p.faces.push_back(top);
  for (int k = 0; k < m; ++k) p.faces.push_back({k, (k + 1) % m, m + (k + 1) % m, m + k});
  return p;
}

// Rhombic prism: long diagonal h along x (the two sharp vertices), vertex angle 180 - 2A degrees
// at those vertices (A = 45: a square), thickness w along z.
inline ConvexPiece rhomboid(double angularity_deg, double h, double w)
{
  constexpr double pi = 3.14159265358979323846;
  const double half_short = 0.5 * h * std::tan((90.0 - angularity_deg) * pi / 180.0);
  return prism({{0.5 * h, 0.0}, {0.0, half_short}, {-0.5 * h, 0.0}, {0.0, -half_short}}, w);
}

inline ConvexPiece box(double lx, double ly, double lz)
{
  return prism({{-0.5 * lx, -0.5 * ly}, {0.5 * lx, -0.5 * ly}, {0.5 * lx, 0.5 * ly}, {-0.5 * lx, 0.5 * ly}}, lz);
}

}    // namespace erosim

#endif
