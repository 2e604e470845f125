// Erodent definitions: the text format read by fix erodent, its parser and the build of a
// rigid body (mass, centroid, principal inertia and frame) from it.  No LAMMPS types.
//
// Format (one or more blocks; '#' starts a comment; numbers in the LAMMPS units of the run):
//
//   erodent <id>
//     density <rho>            | mass <m>        (one of them)
//     position <x> <y> <z>     centroid in the lab frame
//     quaternion <w> <x> <y> <z>   orientation of the shape's own frame (default 1 0 0 0)
//     velocity <vx> <vy> <vz>  (default 0)
//     omega <wx> <wy> <wz>     angular velocity, lab frame (default 0)
//     activate <t>             simulation time at which it starts to move and touch (default 0)
//     | activate after_previous  when every erodent defined before it has struck the target
//                              and left it (out of contact, moving away from the surface)
//     | activate with_previous   in the same step as the erodent defined just before it (a
//                              launch group; not allowed for the first erodent)
//     shape rhomboid <A_deg> <h> <w>     | shape box <lx> <ly> <lz>
//     | shape hull <n>  followed by n vertex lines "x y z" (convex hull of the points)
//     | piece <nv> <nf>  followed by nv vertex lines "x y z" and nf face lines
//                        "k i1 ... ik" (0-based, counter-clockwise seen from outside);
//                        several pieces make one concave erodent from convex parts
//   end
#ifndef EROSIM_GEOMETRY_ERODENT_SPEC_H
#define EROSIM_GEOMETRY_ERODENT_SPEC_H

#include "polyhedron.h"

#include "../material/tensor.h"

#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace erosim {

struct ErodentSpec {
  int id = 0;
  double density = 0.0, mass = 0.0;
  Vec3 position, velocity, omega;
  Quat orientation;
  double activate_time = 0.0;
  bool activate_after_previous = false;
  bool activate_with_previous = false;
  std::vector<ConvexPiece> pieces;
  int line = 0;    // where it was defined, for messages
};

// A rigid erodent ready for dynamics: pieces in the principal frame about the centroid.
struct ErodentBody {
  int id = 0;
  double mass = 0.0, volume = 0.0;
  Vec3 principal;                 // principal moments of inertia
  std::vector<ConvexPiece> pieces;
  double bounding_radius = 0.0;   // of all vertices about the centroid
  Vec3 x, v, L;                   // centroid, velocity, lab angular momentum
  Quat q;                         // principal frame -> lab
  double activate_time = 0.0;
  bool activate_after_previous = false;    // instead of activate_time
  bool activate_with_previous = false;     // instead of activate_time: with the erodent before
};

class TokenStream {
 public:
  explicit TokenStream(const std::string &text)
  {
    std::istringstream in(text);
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ls(line);
      std::string w;
      while (ls >> w) tokens_.push_back({w, lineno});
    }
  }
  bool done() const { return pos_ >= tokens_.size(); }
  int line() const { return done() ? (tokens_.empty() ? 0 : tokens_.back().second) : tokens_[pos_].second; }
  std::string peek() const { return done() ? std::string() : tokens_[pos_].first; }
  std::string next() { return done() ? std::string() : tokens_[pos_++].first; }

 private:
  std::vector<std::pair<std::string, int>> tokens_;
  size_t pos_ = 0;
};

// Parses erodent blocks; returns "" or "line N: message".  'source' names the file in messages.
inline std::string parse_erodents(const std::string &text, std::vector<ErodentSpec> &out)
{
  TokenStream ts(text);
  auto fail = [&](int line, const std::string &msg) { return "line " + std::to_string(line) + ": " + msg; };
  auto number = [&](const std::string &what, double &v) -> std::string {
    const int line = ts.line();
    const std::string w = ts.next();
    if (w.empty()) return fail(line, "expected a number for " + what + ", found the end of the input");
    char *end = nullptr;
    v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0') return fail(line, "expected a number for " + what + ", found '" + w + "'");
    if (!std::isfinite(v)) return fail(line, what + " = " + w + " is not a finite number");
    return "";
  };
  auto integer = [&](const std::string &what, long &v, long lo, long hi) -> std::string {
    const int line = ts.line();
    const std::string w = ts.next();
    char *end = nullptr;
    v = std::strtol(w.c_str(), &end, 10);
    if (w.empty() || *end != '\0') return fail(line, "expected an integer for " + what + ", found '" + w + "'");
    if (v < lo || v > hi)
      return fail(line, what + " = " + w + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return "";
  };
  auto vec = [&](const std::string &what, Vec3 &v) -> std::string {
    std::string e;
    if (!(e = number(what + " x", v.x)).empty() || !(e = number(what + " y", v.y)).empty() ||
        !(e = number(what + " z", v.z)).empty())
      return e;
    return "";
  };

  std::set<int> ids;
  while (!ts.done()) {
    const int line = ts.line();
    const std::string key = ts.next();
    if (key != "erodent") return fail(line, "expected 'erodent <id>', found '" + key + "'");
    ErodentSpec e;
    e.line = line;
    long id = 0;
    std::string err = integer("erodent id", id, 1, 100000000);
    if (!err.empty()) return err;
    e.id = static_cast<int>(id);
    if (!ids.insert(e.id).second) return fail(line, "erodent id " + std::to_string(e.id) + " is used twice");
    const std::string who = "erodent " + std::to_string(e.id);
    bool have_density = false, have_mass = false, have_position = false, closed = false;
    while (!ts.done()) {
      const int kl = ts.line();
      const std::string k = ts.next();
      if (k == "end") {
        closed = true;
        break;
      } else if (k == "density") {
        if (!(err = number("density", e.density)).empty()) return err;
        if (!(e.density > 0.0)) return fail(kl, who + ": density = " + fmt_num(e.density) + " must be > 0");
        have_density = true;
      } else if (k == "mass") {
        if (!(err = number("mass", e.mass)).empty()) return err;
        if (!(e.mass > 0.0)) return fail(kl, who + ": mass = " + fmt_num(e.mass) + " must be > 0");
        have_mass = true;
      } else if (k == "position") {
        if (!(err = vec("position", e.position)).empty()) return err;
        have_position = true;
      } else if (k == "velocity") {
        if (!(err = vec("velocity", e.velocity)).empty()) return err;
      } else if (k == "omega") {
        if (!(err = vec("omega", e.omega)).empty()) return err;
      } else if (k == "activate" && ts.peek() == "after_previous") {
        ts.next();
        e.activate_after_previous = true;
        e.activate_with_previous = false;
      } else if (k == "activate" && ts.peek() == "with_previous") {
        ts.next();
        if (out.empty())
          return fail(kl, who + ": activate with_previous needs an erodent defined before it (this is the first)");
        e.activate_with_previous = true;
        e.activate_after_previous = false;
      } else if (k == "activate") {
        if (!(err = number("activate (a time, after_previous or with_previous)", e.activate_time)).empty()) return err;
        e.activate_after_previous = e.activate_with_previous = false;
        if (e.activate_time < 0.0) return fail(kl, who + ": activate time must be >= 0");
      } else if (k == "quaternion") {
        Quat q;
        if (!(err = number("quaternion w", q.w)).empty() || !(err = number("quaternion x", q.x)).empty() ||
            !(err = number("quaternion y", q.y)).empty() || !(err = number("quaternion z", q.z)).empty())
          return err;
        const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
        if (std::fabs(n - 1.0) > 1e-6)
          return fail(kl, who + ": quaternion norm " + fmt_num(n) + " must be 1 (within 1e-6)");
        e.orientation = qnormalize(q);
      } else if (k == "shape") {
        const std::string kind = ts.next();
        if (kind == "rhomboid") {
          double a, h, w;
          if (!(err = number("rhomboid angularity", a)).empty() || !(err = number("rhomboid h", h)).empty() ||
              !(err = number("rhomboid w", w)).empty())
            return err;
          if (!(a > 0.0 && a < 90.0)) return fail(kl, who + ": rhomboid angularity A = " + fmt_num(a) + " must be in (0, 90) degrees");
          if (!(h > 0.0) || !(w > 0.0)) return fail(kl, who + ": rhomboid h and w must be > 0");
          e.pieces.push_back(rhomboid(a, h, w));
        } else if (kind == "box") {
          Vec3 l;
          if (!(err = vec("box size", l)).empty()) return err;
          if (!(l.x > 0.0 && l.y > 0.0 && l.z > 0.0)) return fail(kl, who + ": box sizes must be > 0");
          e.pieces.push_back(box(l.x, l.y, l.z));
        } else if (kind == "hull") {
          long nv;
          if (!(err = integer("hull vertex count", nv, 4, 200)).empty()) return err;
          std::vector<Vec3> pts(nv);
          for (auto &p : pts)
            if (!(err = vec("hull vertex", p)).empty()) return err;
          ConvexPiece piece;
          const std::string herr = convex_hull(pts, piece);
          if (!herr.empty()) return fail(kl, who + ": " + herr);
          e.pieces.push_back(piece);
        } else {
          return fail(kl, who + ": shape '" + kind + "' unknown; allowed: rhomboid A h w, box lx ly lz, hull n");
        }
      } else if (k == "piece") {
        long nv, nf;
        if (!(err = integer("piece vertex count", nv, 4, 100000)).empty()) return err;
        if (!(err = integer("piece face count", nf, 4, 100000)).empty()) return err;
        ConvexPiece piece;
        piece.vertices.resize(nv);
        for (auto &p : piece.vertices)
          if (!(err = vec("piece vertex", p)).empty()) return err;
        for (long f = 0; f < nf; ++f) {
          long nk;
          if (!(err = integer("face vertex count", nk, 3, 1000)).empty()) return err;
          std::vector<int> face(nk);
          for (auto &idx : face) {
            long v;
            if (!(err = integer("face vertex index", v, 0, nv - 1)).empty()) return err;
            idx = static_cast<int>(v);
          }
          piece.faces.push_back(face);
        }
        e.pieces.push_back(piece);
      } else {
        return fail(kl, who + ": unknown keyword '" + k +
                    "'; allowed: density, mass, position, quaternion, velocity, omega, activate, shape, piece, end");
      }
    }
    if (!closed) return fail(ts.line(), who + ": missing 'end'");
    if (have_density == have_mass) return fail(line, who + ": give exactly one of 'density' or 'mass'");
    if (!have_position) return fail(line, who + ": missing 'position'");
    if (e.pieces.empty()) return fail(line, who + ": no geometry ('shape' or 'piece')");
    out.push_back(e);
  }
  if (out.empty()) return "no erodent defined";
  return "";
}

// Builds the rigid body: checks every piece, computes mass properties, moves the pieces to the
// principal frame about the centroid.  In 2D (plane strain) every piece must be a prism along z;
// its z-extent is rescaled to one length unit so that mass and inertia are per unit thickness.
inline std::string build_body(const ErodentSpec &spec, int dimension, ErodentBody &body)
{
  const std::string who = "erodent " + std::to_string(spec.id);
  if (dimension == 2 && (std::fabs(spec.orientation.x) > 1e-9 || std::fabs(spec.orientation.y) > 1e-9))
    return who + ": in 2D the quaternion may only rotate about z (x and y components must be 0)";
  std::vector<ConvexPiece> pieces = spec.pieces;
  for (size_t k = 0; k < pieces.size(); ++k) {
    const std::string where = who + " piece " + std::to_string(k + 1);
    std::string err = check_and_build_planes(pieces[k], where);
    if (!err.empty()) return err;
    if (dimension == 2) {
      double zlo = 1e300, zhi = -1e300;
      for (const auto &v : pieces[k].vertices) {
        zlo = std::min(zlo, v.z);
        zhi = std::max(zhi, v.z);
      }
      for (const auto &pl : pieces[k].planes)
        if (std::fabs(pl.n.z) > 1e-9 && std::fabs(std::fabs(pl.n.z) - 1.0) > 1e-9)
          return where + ": in 2D every piece must be a prism along z (a face is inclined to z)";
      for (auto &v : pieces[k].vertices) v.z = (v.z - 0.5 * (zlo + zhi)) / (zhi - zlo);
      err = check_and_build_planes(pieces[k], where);
      if (!err.empty()) return err;
    }
  }
  const MassProperties mp = mass_properties(pieces);
  if (!(mp.volume > 0.0)) return who + ": zero volume";
  body.id = spec.id;
  body.volume = mp.volume;
  const double density = spec.mass > 0.0 ? spec.mass / mp.volume : spec.density;
  body.mass = density * mp.volume;

  // principal axes
  Sym3 inertia = {mp.inertia[0][0], mp.inertia[1][1], mp.inertia[2][2], mp.inertia[0][1], mp.inertia[0][2],
                  mp.inertia[1][2]};
  double ev[3];
  Mat3 evec;
  eigen_sym(inertia, ev, evec);
  if (dimension == 2) {
    // keep z as the third principal axis: in-plane eigenvectors from the x-y block
    const double a = mp.inertia[0][0], b = mp.inertia[1][1], c = mp.inertia[0][1];
    const double theta = 0.5 * std::atan2(2.0 * c, a - b);
    evec = Mat3();
    evec.m[0][0] = std::cos(theta);
    evec.m[1][0] = std::sin(theta);
    evec.m[0][1] = -std::sin(theta);
    evec.m[1][1] = std::cos(theta);
    evec.m[2][2] = 1.0;
    const double ct = std::cos(theta), st = std::sin(theta);
    ev[0] = a * ct * ct + 2 * c * ct * st + b * st * st;
    ev[1] = a * st * st - 2 * c * ct * st + b * ct * ct;
    ev[2] = mp.inertia[2][2];
  }
  double r[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = evec.m[i][j];
  // right-handed frame
  const double det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
      r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
  if (det < 0.0)
    for (int i = 0; i < 3; ++i) r[i][2] = -r[i][2];
  body.principal = {density * ev[0], density * ev[1], density * ev[2]};
  body.bounding_radius = 0.0;
  for (auto &p : pieces) {
    for (auto &v : p.vertices) {
      v = rotate_back(r, v - mp.centroid);
      body.bounding_radius = std::max(body.bounding_radius, norm(v));
    }
    const std::string err = check_and_build_planes(p, who);
    if (!err.empty()) return err;
  }
  body.pieces = pieces;
  // orientation: shape frame -> lab is spec.orientation; principal -> shape frame is r
  double rs[3][3], rl[3][3];
  qmatrix(spec.orientation, rs);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rl[i][j] = rs[i][0] * r[0][j] + rs[i][1] * r[1][j] + rs[i][2] * r[2][j];
  body.q = qfrom_matrix(rl);
  body.x = spec.position;
  body.v = spec.velocity;
  body.L = angular_momentum(body.q, spec.omega, body.principal);
  body.activate_time = spec.activate_time;
  body.activate_after_previous = spec.activate_after_previous;
  body.activate_with_previous = spec.activate_with_previous;
  if (dimension == 2) {
    body.x.z = 0.0;
    body.v.z = 0.0;
    body.L = {0.0, 0.0, body.principal.z * spec.omega.z};
  }
  return "";
}

}    // namespace erosim

#endif
