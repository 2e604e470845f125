// Quaternions and rigid-body rotation for the erodents (no LAMMPS types).
// Convention: q = (w, x, y, z) rotates body-frame vectors into the lab frame, v_lab = R(q) v_body.
#ifndef EROSIM_GEOMETRY_QUATERNION_H
#define EROSIM_GEOMETRY_QUATERNION_H

#include <cmath>

namespace erosim {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

inline Vec3 operator+(const Vec3 &a, const Vec3 &b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3 &a, const Vec3 &b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, const Vec3 &a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const Vec3 &a, const Vec3 &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3 &a, const Vec3 &b)
{
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3 &a) { return std::sqrt(dot(a, a)); }
// The component along lab axis 0 (x), 1 (y) or 2 (z), as LAMMPS indexes x[i][axis].
inline double component(const Vec3 &a, int axis) { return axis == 0 ? a.x : (axis == 1 ? a.y : a.z); }

struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

inline Quat qmul(const Quat &a, const Quat &b)
{
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline Quat qnormalize(const Quat &q)
{
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

// Rotation by angle about a unit axis.
inline Quat qaxis(const Vec3 &axis, double angle)
{
  const double s = std::sin(0.5 * angle);
  return {std::cos(0.5 * angle), s * axis.x, s * axis.y, s * axis.z};
}

// Row-major rotation matrix of q.
inline void qmatrix(const Quat &q, double r[3][3])
{
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  r[0][0] = 1 - 2 * (y * y + z * z);
  r[0][1] = 2 * (x * y - w * z);
  r[0][2] = 2 * (x * z + w * y);
  r[1][0] = 2 * (x * y + w * z);
  r[1][1] = 1 - 2 * (x * x + z * z);
  r[1][2] = 2 * (y * z - w * x);
  r[2][0] = 2 * (x * z - w * y);
  r[2][1] = 2 * (y * z + w * x);
  r[2][2] = 1 - 2 * (x * x + y * y);
}

inline Vec3 rotate(const double r[3][3], const Vec3 &v)
{
  return {r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z, r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
          r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z};
}

inline Vec3 rotate_back(const double r[3][3], const Vec3 &v)
{
  return {r[0][0] * v.x + r[1][0] * v.y + r[2][0] * v.z, r[0][1] * v.x + r[1][1] * v.y + r[2][1] * v.z,
          r[0][2] * v.x + r[1][2] * v.y + r[2][2] * v.z};
}

// Quaternion of a row-major rotation matrix (Shepperd's method).
inline Quat qfrom_matrix(const double r[3][3])
{
  const double tr = r[0][0] + r[1][1] + r[2][2];
  Quat q;
  if (tr > 0.0) {
    const double s = 2.0 * std::sqrt(1.0 + tr);
    q = {0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s};
  } else if (r[0][0] > r[1][1] && r[0][0] > r[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]);
    q = {(r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s};
  } else if (r[1][1] > r[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]);
    q = {(r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]);
    q = {(r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s};
  }
  return qnormalize(q);
}

// Free rotation of a rigid body over dt by the symmetric splitting of Dullweber, Leimkuhler and
// McLachlan (1997): exact rotations about the principal axes x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2).
// The angular momentum L is in the lab frame and conserved; q advances.  Symplectic and
// time-reversible, with |L| and the rotational energy bounded.  principal = (I1, I2, I3).
inline void free_rotation(Quat &q, const Vec3 &L, const Vec3 &principal, double dt)
{
  auto step = [&](int axis, double h) {
    double r[3][3];
    qmatrix(q, r);
    const Vec3 lb = rotate_back(r, L);    // body-frame angular momentum
    const double comp = axis == 0 ? lb.x : (axis == 1 ? lb.y : lb.z);
    const double inertia = axis == 0 ? principal.x : (axis == 1 ? principal.y : principal.z);
    if (inertia <= 0.0) return;
    const double angle = h * comp / inertia;
    const Vec3 ax = axis == 0 ? Vec3{1, 0, 0} : (axis == 1 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    q = qnormalize(qmul(q, qaxis(ax, angle)));    // rotate about the body axis
  };
  step(0, 0.5 * dt);
  step(1, 0.5 * dt);
  step(2, dt);
  step(1, 0.5 * dt);
  step(0, 0.5 * dt);
}

// Lab-frame angular velocity from the lab angular momentum.
inline Vec3 angular_velocity(const Quat &q, const Vec3 &L, const Vec3 &principal)
{
  double r[3][3];
  qmatrix(q, r);
  const Vec3 lb = rotate_back(r, L);
  const Vec3 wb = {principal.x > 0 ? lb.x / principal.x : 0.0, principal.y > 0 ? lb.y / principal.y : 0.0,
                   principal.z > 0 ? lb.z / principal.z : 0.0};
  return rotate(r, wb);
}

// Lab-frame angular momentum from the lab angular velocity.
inline Vec3 angular_momentum(const Quat &q, const Vec3 &omega, const Vec3 &principal)
{
  double r[3][3];
  qmatrix(q, r);
  const Vec3 wb = rotate_back(r, omega);
  return rotate(r, Vec3{principal.x * wb.x, principal.y * wb.y, principal.z * wb.z});
}

}    // namespace erosim

#endif
