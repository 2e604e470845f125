// Unit tests of the erodent geometry (no LAMMPS): mass properties against analytic values,
// mesh checks, the file parser, the rigid-body rotation.
#include "geometry/body_contact.h"
#include "geometry/contact_law.h"
#include "geometry/erodent_spec.h"
#include "geometry/pair_substeps.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace erosim;

namespace {

ConvexPiece tetrahedron(double a)
{
  ConvexPiece p;
  p.vertices = {{0, 0, 0}, {a, 0, 0}, {0, a, 0}, {0, 0, a}};
  p.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return p;
}

}    // namespace

TEST(MassProperties, Cube)
{
  ConvexPiece c = box(2.0, 2.0, 2.0);
  ASSERT_EQ(check_and_build_planes(c, "cube"), "");
  const MassProperties m = mass_properties({c});
  EXPECT_NEAR(m.volume, 8.0, 1e-12);
  EXPECT_NEAR(norm(m.centroid), 0.0, 1e-12);
  // I = V (a^2 + a^2)/12 per unit density
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m.inertia[i][j], i == j ? 8.0 * 8.0 / 12.0 : 0.0, 1e-12);
}

TEST(MassProperties, RhombicPrism)
{
  // A = 60 deg: diagonals h and h tan 30; area = h * h tan30 / 2
  const double h = 5.78e-3, w = 3.2e-3, s = h * std::tan(30.0 * M_PI / 180.0);
  ConvexPiece r = rhomboid(60.0, h, w);
  ASSERT_EQ(check_and_build_planes(r, "rhomboid"), "");
  const MassProperties m = mass_properties({r});
  const double area = 0.5 * h * s, vol = area * w;
  EXPECT_NEAR(m.volume, vol, 1e-12 * vol);
  // rhombus with diagonals p (x) and q (y): Ixx(area) = p q^3 / 48, Iyy = p^3 q / 48
  const double ixx_a = h * s * s * s / 48.0, iyy_a = h * h * h * s / 48.0;
  EXPECT_NEAR(m.inertia[0][0], w * ixx_a + vol * w * w / 12.0, 1e-9 * m.inertia[0][0]);
  EXPECT_NEAR(m.inertia[1][1], w * iyy_a + vol * w * w / 12.0, 1e-9 * m.inertia[1][1]);
  EXPECT_NEAR(m.inertia[2][2], w * (ixx_a + iyy_a), 1e-9 * m.inertia[2][2]);
  EXPECT_NEAR(m.inertia[0][1], 0.0, 1e-12 * m.inertia[2][2]);
}

TEST(MassProperties, Tetrahedron)
{
  const double a = 3.0;
  ConvexPiece t = tetrahedron(a);
  ASSERT_EQ(check_and_build_planes(t, "tet"), "");
  const MassProperties m = mass_properties({t});
  EXPECT_NEAR(m.volume, a * a * a / 6.0, 1e-12);
  EXPECT_NEAR(m.centroid.x, a / 4.0, 1e-12);
  EXPECT_NEAR(m.centroid.y, a / 4.0, 1e-12);
  // right-corner tetrahedron about its centroid: covariances C_xx = 3 V a^2/80, C_xy = -V a^2/80,
  // so I_xx = C_yy + C_zz = 3 V a^2 / 40 and I_xy = -C_xy = V a^2 / 80
  const double V = a * a * a / 6.0;
  EXPECT_NEAR(m.inertia[0][0], V * 3.0 * a * a / 40.0, 1e-12);
  EXPECT_NEAR(m.inertia[0][1], V * a * a / 80.0, 1e-12);
}

TEST(MeshChecks, NameTheFault)
{
  ConvexPiece open = tetrahedron(1.0);
  open.faces.pop_back();
  open.faces.push_back({1, 2, 3});
  open.faces.back() = {1, 3, 2};    // same edges, wrong sense -> duplicated directed edges
  EXPECT_NE(check_and_build_planes(open, "e1").find("same direction"), std::string::npos);

  ConvexPiece missing = tetrahedron(1.0);
  missing.faces.pop_back();
  EXPECT_NE(check_and_build_planes(missing, "e1").find("faces"), std::string::npos);

  ConvexPiece inside_out = tetrahedron(1.0);
  for (auto &f : inside_out.faces) std::reverse(f.begin(), f.end());
  EXPECT_NE(check_and_build_planes(inside_out, "e1").find("inside-out"), std::string::npos);

  ConvexPiece flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  flat.faces = {{0, 1, 3, 2}, {0, 2, 3, 1}, {0, 1, 2}, {1, 3, 2}};
  EXPECT_FALSE(check_and_build_planes(flat, "e1").empty());

  // a concave "arrow" prism is not one convex piece
  ConvexPiece arrow = prism({{0, 0}, {2, 1}, {0, 2}, {0.5, 1}}, 1.0);
  EXPECT_NE(check_and_build_planes(arrow, "e1").find("not convex"), std::string::npos);
}

TEST(SignedDistance, InsideAndOutside)
{
  ConvexPiece c = box(2.0, 2.0, 2.0);
  ASSERT_EQ(check_and_build_planes(c, "cube"), "");
  int face;
  EXPECT_NEAR(plane_distance(c, {0.0, 0.0, 0.9}, face), -0.1, 1e-12);
  EXPECT_NEAR(c.planes[face].n.z, 1.0, 1e-12);
  EXPECT_NEAR(plane_distance(c, {0.0, 1.3, 0.0}, face), 0.3, 1e-12);
  EXPECT_NEAR(c.planes[face].n.y, 1.0, 1e-12);
}

TEST(ConvexHull, OfACubeHasSixQuadFaces)
{
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  pts.push_back({0.5, 0.5, 0.5});    // interior point is dropped from the faces
  ConvexPiece hull;
  ASSERT_EQ(convex_hull(pts, hull), "");
  EXPECT_EQ(hull.faces.size(), 6u);
  ASSERT_EQ(check_and_build_planes(hull, "hull"), "");
  EXPECT_NEAR(mass_properties({hull}).volume, 1.0, 1e-12);
}

TEST(ConvexHull, PointsInsideAFaceOrRepeatedAreNoCorners)
{
  // a unit cube with the centre of its top face, the midpoint of a bottom edge and a repeated
  // corner: still six quadrilaterals on the 8 corners (the points inside a face once made the
  // top face a star and its edges ran twice the same way)
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  pts.push_back({0.5, 0.5, 1.0});
  pts.push_back({0.5, 0.0, 0.0});
  pts.push_back({1.0, 1.0, 1.0});
  ConvexPiece hull;
  ASSERT_EQ(convex_hull(pts, hull), "");
  EXPECT_EQ(hull.vertices.size(), 8u);
  ASSERT_EQ(hull.faces.size(), 6u);
  for (const auto &f : hull.faces) EXPECT_EQ(f.size(), 4u);
  ASSERT_EQ(check_and_build_planes(hull, "hull"), "");
  EXPECT_NEAR(mass_properties({hull}).volume, 1.0, 1e-12);
}

TEST(Parser, BuildsBodiesAndReportsLines)
{
  std::vector<ErodentSpec> specs;
  const std::string text =
      "# two erodents\n"
      "erodent 1\n density 7800\n position 0 0 1e-3\n velocity 0 0 -45\n shape rhomboid 45 4.75e-3 3.2e-3\nend\n"
      "erodent 2\n mass 2.0\n position 1 0 0\n quaternion 1 0 0 0\n shape box 1 2 3\n activate 1e-5\nend\n";
  ASSERT_EQ(parse_erodents(text, specs), "");
  ASSERT_EQ(specs.size(), 2u);
  ErodentBody b;
  ASSERT_EQ(build_body(specs[1], 3, b), "");
  EXPECT_NEAR(b.mass, 2.0, 1e-12);
  // principal moments of a 1x2x3 box of mass 2 are m(b^2+c^2)/12 etc., in some order
  const double moments[3] = {b.principal.x, b.principal.y, b.principal.z};
  const double expected[3] = {2.0 * 13.0 / 12.0, 2.0 * 10.0 / 12.0, 2.0 * 5.0 / 12.0};
  for (double e : expected) {
    bool found = false;
    for (double m : moments) found = found || std::fabs(m - e) < 1e-12;
    EXPECT_TRUE(found) << e;
  }
  EXPECT_NEAR(b.activate_time, 1e-5, 1e-20);
  EXPECT_FALSE(b.activate_after_previous);
  std::vector<ErodentSpec> chained;
  ASSERT_EQ(parse_erodents("erodent 3\n density 1\n position 0 0 0\n activate after_previous\n shape box 1 1 1\nend\n",
                           chained), "");
  ErodentBody c;
  ASSERT_EQ(build_body(chained[0], 3, c), "");
  EXPECT_TRUE(c.activate_after_previous);
  EXPECT_FALSE(c.activate_with_previous);
  // a launch group: the second erodent comes with the first
  std::vector<ErodentSpec> group;
  ASSERT_EQ(parse_erodents("erodent 1 density 1 position 0 0 0 activate after_previous shape box 1 1 1 end\n"
                           "erodent 2 density 1 position 2 0 0 activate with_previous shape box 1 1 1 end\n",
                           group), "");
  ErodentBody g;
  ASSERT_EQ(build_body(group[1], 3, g), "");
  EXPECT_TRUE(g.activate_with_previous);
  EXPECT_FALSE(g.activate_after_previous);

  std::vector<ErodentSpec> bad;
  EXPECT_NE(parse_erodents("erodent 1\n density -3\nend\n", bad).find("line 2: erodent 1: density = -3 must be > 0"),
            std::string::npos);
  bad.clear();
  EXPECT_NE(parse_erodents("erodent 1\n density 1\n position 0 0\n", bad).find("line"), std::string::npos);
  bad.clear();
  EXPECT_NE(parse_erodents("erodent 1\n density 1 position 0 0 0 shape box 1 1 1 end\nerodent 1\n density 1 "
                           "position 0 0 0 shape box 1 1 1 end\n", bad).find("used twice"),
            std::string::npos);
  bad.clear();
  EXPECT_NE(parse_erodents("erodent 1 density 1 position 0 0 0 shape box 1 1 nan end\n", bad).find("not a finite"),
            std::string::npos);
  bad.clear();
  EXPECT_NE(parse_erodents("erodent 1 density 1 position 0 0 0 activate later shape box 1 1 1 end\n", bad)
                .find("expected a number for activate (a time, after_previous or with_previous), found 'later'"),
            std::string::npos);
  bad.clear();
  EXPECT_NE(parse_erodents("erodent 7 density 1 position 0 0 0 activate with_previous shape box 1 1 1 end\n", bad)
                .find("line 1: erodent 7: activate with_previous needs an erodent defined before it"),
            std::string::npos);
}

TEST(Vec3, ComponentIndexesTheLabAxesAsLammpsDoes)
{
  // fix erodent reads the erodent's height and speed along `up` (1: y, 2: z) with this
  const Vec3 a = {1.5, -2.0, 7.25};
  EXPECT_EQ(component(a, 0), 1.5);
  EXPECT_EQ(component(a, 1), -2.0);
  EXPECT_EQ(component(a, 2), 7.25);
}

TEST(RigidBody, FreeRotationConservesEnergyAndMomentum)
{
  // an asymmetric top spinning about an axis near the intermediate one
  const Vec3 I = {1.0, 2.0, 3.0};
  Quat q;
  const Vec3 L = {0.1, 2.0, 0.1};
  const double e0 = 0.5 * (L.x * L.x / I.x + L.y * L.y / I.y + L.z * L.z / I.z);
  for (int s = 0; s < 20000; ++s) free_rotation(q, L, I, 1e-3);
  const Vec3 w = angular_velocity(q, L, I);
  const Vec3 back = angular_momentum(q, w, I);
  EXPECT_NEAR(norm(back - L), 0.0, 1e-12);
  double r[3][3];
  qmatrix(q, r);
  const Vec3 lb = rotate_back(r, L);
  const double e = 0.5 * (lb.x * lb.x / I.x + lb.y * lb.y / I.y + lb.z * lb.z / I.z);
  EXPECT_NEAR(e, e0, 1e-4 * e0);
}

TEST(OffsetRadius, OfACubeIsItsGrownCorner)
{
  // cube of half side 1 grown by 0.1 along every face normal: corners at 1.1 (+-1, +-1, +-1)
  ConvexPiece c = box(2.0, 2.0, 2.0);
  ASSERT_EQ(check_and_build_planes(c, "cube"), "");
  EXPECT_NEAR(offset_radius(c, 0.1), std::sqrt(3.0) * 1.1, 1e-12);
}

TEST(OffsetRadius, ReachesBeyondASharpEdgeByOffsetOverSinHalfAngle)
{
  // rhombic prism with 20 deg sharp vertices (half angle 10 deg), h = 2, thickness 0.2: grown by
  // r, its apex edge moves out along x to 1 + r / sin(10 deg), its ends to z = +-(0.1 + r); the
  // bounding radius plus r (the old contact reach) falls short of it
  constexpr double pi = 3.14159265358979323846;
  const double r = 0.01;
  ConvexPiece p = rhomboid(80.0, 2.0, 0.2);
  ASSERT_EQ(check_and_build_planes(p, "wedge"), "");
  const double apex = 1.0 + r / std::sin(10.0 * pi / 180.0);
  EXPECT_NEAR(offset_radius(p, r), std::hypot(apex, 0.1 + r), 1e-12);
  double bounding = 0.0;
  for (const auto &v : p.vertices) bounding = std::max(bounding, norm(v));
  EXPECT_LT(bounding + r, apex - 0.04);
  // the grown region really reaches there: touching just inside the apex, not just outside
  int face;
  EXPECT_LT(plane_distance(p, {apex - 1e-6, 0.0, 0.0}, face), r);
  EXPECT_GT(plane_distance(p, {apex + 1e-6, 0.0, 0.0}, face), r);
}

TEST(ContactNormal, IsTheFaceNormalOrTheBisectorOnATie)
{
  ConvexPiece c = box(2.0, 2.0, 2.0);
  ASSERT_EQ(check_and_build_planes(c, "cube"), "");
  int face;
  // beside the +x face: its normal
  const Vec3 a = {1.05, 0.2, -0.3};
  Vec3 n = contact_normal(c, a, plane_distance(c, a, face), 1e-12, false);
  EXPECT_NEAR(n.x, 1.0, 1e-12);
  EXPECT_NEAR(std::fabs(n.y) + std::fabs(n.z), 0.0, 1e-12);
  // on the diagonal of the grown (+x, -z) edge, rounded one way: the bisector, not one face
  const Vec3 b = {1.05 + 1e-15, 0.2, -1.05};
  n = contact_normal(c, b, plane_distance(c, b, face), 1e-12, false);
  EXPECT_NEAR(n.x, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(n.z, -std::sqrt(0.5), 1e-12);
  // at a grown corner: the three faces' diagonal
  const Vec3 corner = {1.05, -1.05, 1.05};
  n = contact_normal(c, corner, plane_distance(c, corner, face), 1e-12, false);
  EXPECT_NEAR(n.x, 1.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(n.y, -1.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(n.z, 1.0 / std::sqrt(3.0), 1e-12);
  // a 2D prism ignores its end faces: beside the +x face and beyond the +z end, still +x
  const Vec3 e = {1.05, 0.0, 1.05};
  n = contact_normal(c, e, 0.05, 1e-12, true);
  EXPECT_NEAR(n.x, 1.0, 1e-12);
}

TEST(BodyContact, SurfaceSamplesAreTheCornersAndEdgePoints)
{
  // a cube of side 2 sampled every 1: 8 corners and one midpoint on each of its 12 edges, all
  // on the surface; a spacing of 0.5 gives 3 points inside each edge: 8 + 36
  ConvexPiece c = box(2.0, 2.0, 2.0);
  ASSERT_EQ(check_and_build_planes(c, "cube"), "");
  const auto pts = surface_samples(c, 1.0, false);
  EXPECT_EQ(pts.size(), 20u);
  int face;
  for (const auto &x : pts) EXPECT_NEAR(plane_distance(c, x, face), 0.0, 1e-12);
  EXPECT_EQ(surface_samples(c, 0.5, false).size(), 44u);
  // in 2D the square outline only, in the plane z = 0: 4 corners and 4 midpoints
  const auto flat = surface_samples(c, 1.0, true);
  EXPECT_EQ(flat.size(), 8u);
  for (const auto &x : flat) EXPECT_EQ(x.z, 0.0);
}

TEST(BodyContact, PenetrationIsTheDepthBelowTheNearestFaceOfTheDeepestPiece)
{
  // a body of two cubes of side 2 side by side, x in [-2, 0] and [0, 2]: the point (0.9, 0.9, 0)
  // lies in the right one, 0.9 from its -x face and 0.1 from its +y face: 0.1 deep, way out +y
  ConvexPiece left = box(2.0, 2.0, 2.0), right = box(2.0, 2.0, 2.0);
  for (auto &v : left.vertices) v.x -= 1.0;
  for (auto &v : right.vertices) v.x += 1.0;
  ASSERT_EQ(check_and_build_planes(left, "left"), "");
  ASSERT_EQ(check_and_build_planes(right, "right"), "");
  const std::vector<ConvexPiece> body = {left, right};
  Penetration p = penetration(body, {0.9, 0.9, 0.0}, false);
  EXPECT_NEAR(p.depth, 0.1, 1e-12);
  EXPECT_EQ(p.piece, 1);
  EXPECT_NEAR(p.normal.y, 1.0, 1e-12);
  // outside both: negative depth, the distance to the nearest face plane
  p = penetration(body, {1.0, 1.3, 0.0}, false);
  EXPECT_NEAR(p.depth, -0.3, 1e-12);
  // in 2D the end faces do not count: a point near the +z end is 0.5 deep through +x of right
  p = penetration(body, {1.5, 0.0, 0.95}, true);
  EXPECT_NEAR(p.depth, 0.5, 1e-12);
  EXPECT_NEAR(p.normal.x, 1.0, 1e-12);
}

namespace {

// a box [x0, x1] x [y0, y1] x [-1, 1] with its planes
ConvexPiece box_between(double x0, double x1, double y0, double y1)
{
  ConvexPiece p = box(x1 - x0, y1 - y0, 2.0);
  for (auto &v : p.vertices) {
    v.x += 0.5 * (x0 + x1);
    v.y += 0.5 * (y0 + y1);
  }
  EXPECT_EQ(check_and_build_planes(p, "box"), "");
  return p;
}

// an L of two pieces: a floor [-2, 2] x [-1, 0] and a wall [-2, -1] x [0, 2]; the notch is the
// corner (-1, 0), open towards +x and +y
std::vector<ConvexPiece> l_shape()
{
  return {box_between(-2.0, 2.0, -1.0, 0.0), box_between(-2.0, -1.0, 0.0, 2.0)};
}

}    // namespace

TEST(BodyContact, EveryPieceWithinTheContactRadiusPushesWithItsOwnSpring)
{
  // 0.2 above the floor and 0.3 right of the wall, rc = 0.5, k = 2: (0, 2 x 0.3) + (2 x 0.2, 0)
  const auto body = l_shape();
  const Vec3 f = contact_force(body, {-0.7, 0.2, 0.0}, 0.5, 2.0, 1e-12, true);
  EXPECT_NEAR(f.x, 0.4, 1e-12);
  EXPECT_NEAR(f.y, 0.6, 1e-12);
  EXPECT_NEAR(contact_potential(body, {-0.7, 0.2, 0.0}, 0.5, 2.0, true), 0.5 * 2.0 * (0.09 + 0.04), 1e-12);
  // beyond the floor's reach only the wall... and beyond both, nothing
  EXPECT_NEAR(norm(contact_force(body, {-0.7, 0.6, 0.0}, 0.5, 2.0, 1e-12, true) - Vec3{0.4, 0.0, 0.0}), 0.0, 1e-12);
  EXPECT_EQ(contact_potential(body, {1.0, 0.6, 0.0}, 0.5, 2.0, true), 0.0);
}

TEST(BodyContact, TheFaceTwoPiecesShareIsASmoothValley)
{
  // two cubes side by side share the face x = 0; at depth 0.9 below the top and u from the face,
  // each pushes the other way: k ((rc + u)^2 + (rc - u)^2) / 2 = k (rc^2 + u^2), force -2 k u
  const std::vector<ConvexPiece> body = {box_between(-2.0, 0.0, -1.0, 1.0), box_between(0.0, 2.0, -1.0, 1.0)};
  const double rc = 0.5, k = 3.0;
  for (double u : {-0.2, -1e-9, 0.0, 1e-9, 0.2}) {
    EXPECT_NEAR(contact_potential(body, {u, 0.1, 0.0}, rc, k, false), k * (rc * rc + u * u), 1e-12);
    const Vec3 f = contact_force(body, {u, 0.1, 0.0}, rc, k, 1e-12, false);
    EXPECT_NEAR(f.x, -2.0 * k * u, 1e-12);
    EXPECT_NEAR(f.y, 0.0, 1e-12);
  }
}

TEST(BodyContact, TheForceIsMinusTheGradientOfThePotentialAcrossTheNotch)
{
  // central differences at points of the notch, on both sides of and on its bisector
  // y - 0 = x + 1, where the nearest piece changes: the summed force has no jump there
  const auto body = l_shape();
  const double rc = 0.5, k = 1.0, h = 1e-6;
  for (const Vec3 x : {Vec3{-0.8, 0.2, 0.0}, Vec3{-0.8, 0.15, 0.0}, Vec3{-0.75, 0.2, 0.0}, Vec3{-0.9, 0.05, 0.0},
                       Vec3{-0.6, 0.3, 0.0}}) {
    const Vec3 f = contact_force(body, x, rc, k, 1e-12, true);
    const double gx = (contact_potential(body, x + Vec3{h, 0, 0}, rc, k, true) -
                       contact_potential(body, x - Vec3{h, 0, 0}, rc, k, true)) / (2.0 * h);
    const double gy = (contact_potential(body, x + Vec3{0, h, 0}, rc, k, true) -
                       contact_potential(body, x - Vec3{0, h, 0}, rc, k, true)) / (2.0 * h);
    EXPECT_NEAR(f.x, -gx, 1e-7) << "at (" << x.x << ", " << x.y << ")";
    EXPECT_NEAR(f.y, -gy, 1e-7) << "at (" << x.x << ", " << x.y << ")";
  }
  const Vec3 below = contact_force(body, {-0.8, 0.2 - 1e-9, 0.0}, rc, k, 1e-12, true);
  const Vec3 above = contact_force(body, {-0.8, 0.2 + 1e-9, 0.0}, rc, k, 1e-12, true);
  EXPECT_NEAR(norm(above - below), 0.0, 1e-8);
}

TEST(BodyContact, APointPressedIntoANotchKeepsItsEnergyToSecondOrder)
{
  // a unit mass pushed into the notch by a constant force g and bouncing there on the contact
  // springs (k/m = 1: a period of 2 pi), velocity Verlet for 2000 time units.  With one distance
  // for the whole union (the nearest piece only) the force turns by 90 deg across the bisector
  // and the same run changes its energy by 7 % at dt 0.05, 14 % at 0.1, and is thrown out at
  // 0.2; summed, the error falls as dt^2 or faster.
  const auto body = l_shape();
  const double rc = 0.5, k = 1.0, g = 0.05;
  auto worst = [&](double dt) {
    auto force = [&](const Vec3 &x) {
      return contact_force(body, x, rc, k, 1e-12, true) - Vec3{g / std::sqrt(2.0), g / std::sqrt(2.0), 0.0};
    };
    auto energy = [&](const Vec3 &x, const Vec3 &v) {
      return 0.5 * dot(v, v) + contact_potential(body, x, rc, k, true) + g * (x.x + x.y) / std::sqrt(2.0);
    };
    Vec3 x = {-0.5, 0.45, 0.0}, v = {0.0, -0.3, 0.0}, f = force(x);
    const double e0 = energy(x, v);
    double out = 0.0;
    for (int s = 0; s < static_cast<int>(2000.0 / dt); ++s) {
      v = v + (0.5 * dt) * f;
      x = x + dt * v;
      f = force(x);
      v = v + (0.5 * dt) * f;
      out = std::max(out, std::fabs(energy(x, v) - e0) / std::fabs(e0));
    }
    return out;
  };
  const double coarse = worst(0.1), fine = worst(0.05);
  EXPECT_LT(fine, 5e-3);
  EXPECT_GT(coarse / fine, 3.0);
}

TEST(SurfaceDistance, EuclideanOutsideToFaceEdgeAndVertexAndPlaneDepthInside)
{
  // a cube of side 2 about the origin
  ConvexPiece c = box(2.0, 2.0, 2.0);
  ASSERT_EQ(check_and_build_planes(c, "cube"), "");
  SurfaceDistance d = surface_distance(c, {2.0, 0.3, -0.2}, 1e-12, false);    // off a face
  EXPECT_NEAR(d.value, 1.0, 1e-12);
  EXPECT_NEAR(d.normal.x, 1.0, 1e-12);
  d = surface_distance(c, {2.0, 2.0, 0.5}, 1e-12, false);    // off the edge x = y = 1
  EXPECT_NEAR(d.value, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(d.normal.x, 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(d.normal.z, 0.0, 1e-12);
  d = surface_distance(c, {2.0, -2.0, 3.0}, 1e-12, false);    // off the corner (1, -1, 1)
  EXPECT_NEAR(d.value, std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(d.normal.z, 2.0 / std::sqrt(6.0), 1e-12);
  d = surface_distance(c, {0.5, 0.2, 0.0}, 1e-12, false);    // inside: 0.5 below +x
  EXPECT_NEAR(d.value, -0.5, 1e-12);
  EXPECT_NEAR(d.normal.x, 1.0, 1e-12);
  // the plane distance off that corner is only 2 (the largest of 1, 1, 2)
  int face;
  EXPECT_NEAR(plane_distance(c, {2.0, -2.0, 3.0}, face), 2.0, 1e-12);
}

TEST(SurfaceDistance, ASphereTouchesASharpTipAtItsRadius)
{
  // a 2D wedge of half-angle 15 deg with its tip at the origin, pointing -y: a point r below the
  // tip is r away, where the plane distance says r sin 15 deg (a sphere of radius r held off
  // by r / sin 15 deg = 3.9 r); the summed contact of one piece then pushes straight up
  const double t = std::tan(15.0 * M_PI / 180.0);
  ConvexPiece w;
  w.vertices = {{0, 0, -0.5}, {t, 1, -0.5}, {-t, 1, -0.5}, {0, 0, 0.5}, {t, 1, 0.5}, {-t, 1, 0.5}};
  w.faces = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}};
  ASSERT_EQ(check_and_build_planes(w, "wedge"), "");
  const double r = 0.05;
  const SurfaceDistance d = surface_distance(w, {0.0, -0.5 * r, 0.0}, 1e-12, true);
  EXPECT_NEAR(d.value, 0.5 * r, 1e-12);
  int face;
  EXPECT_NEAR(plane_distance(w, {0.0, -0.5 * r, 0.0}, face), 0.5 * r * std::sin(15.0 * M_PI / 180.0), 1e-12);
  const Vec3 f = contact_force({w}, {0.0, -0.5 * r, 0.0}, r, 1.0, 1e-12, true, true);
  EXPECT_NEAR(f.x, 0.0, 1e-12);
  EXPECT_NEAR(f.y, -0.5 * r, 1e-12);
  EXPECT_EQ(norm(contact_force({w}, {0.0, -1.01 * r, 0.0}, r, 1.0, 1e-12, true, true)), 0.0);
  EXPECT_GT(norm(contact_force({w}, {0.0, -1.01 * r, 0.0}, r, 1.0, 1e-12, true, false)), 0.0);
}

TEST(SurfaceDistance, TheExactContactForceIsMinusTheGradientOffEdgesAndCorners)
{
  // outside a convex piece the Euclidean distance is smooth: central differences agree with the
  // force at points off a face, an edge and a corner of the L's floor, and inside
  const auto body = l_shape();
  const double rc = 0.5, k = 1.0, h = 1e-6;
  for (const Vec3 x : {Vec3{2.2, -0.3, 0.0}, Vec3{2.2, 0.2, 0.0}, Vec3{2.1, 0.15, 0.0}, Vec3{-0.8, 0.2, 0.0},
                       Vec3{-0.9, 0.3, 0.0}, Vec3{1.9, -0.2, 0.0}}) {
    const Vec3 f = contact_force(body, x, rc, k, 1e-12, true, true);
    const double gx = (contact_potential(body, x + Vec3{h, 0, 0}, rc, k, true, true) -
                       contact_potential(body, x - Vec3{h, 0, 0}, rc, k, true, true)) / (2.0 * h);
    const double gy = (contact_potential(body, x + Vec3{0, h, 0}, rc, k, true, true) -
                       contact_potential(body, x - Vec3{0, h, 0}, rc, k, true, true)) / (2.0 * h);
    EXPECT_NEAR(f.x, -gx, 1e-6) << "at (" << x.x << ", " << x.y << ")";
    EXPECT_NEAR(f.y, -gy, 1e-6) << "at (" << x.x << ", " << x.y << ")";
  }
}

TEST(ContactLaw, SpringLessDamperNeverAttractsAndFrictionIsRegularised)
{
  // approaching at 2 (v_n = -2) with a damper of 3: 10 + 6; separating at 5: 10 - 15 < 0 -> 0
  EXPECT_DOUBLE_EQ(penalty_contact(10.0, 3.0, -2.0, {}, 0.5, 1e-3, 1e-3, 1.0).fn, 16.0);
  const ContactForce apart = penalty_contact(10.0, 3.0, 5.0, {1.0, 0.0, 0.0}, 0.5, 1e-3, 1e-3, 1.0);
  EXPECT_EQ(apart.fn, 0.0);
  EXPECT_EQ(norm(apart.ft), 0.0);
  // sliding at 4 along +x, far above the slip floor: Coulomb, mu fn against the motion
  const ContactForce slide = penalty_contact(10.0, 0.0, 0.0, {4.0, 0.0, 0.0}, 0.5, 1e-3, 1e-3, 1.0);
  EXPECT_DOUBLE_EQ(slide.ft.x, -5.0);
  // creeping at 1e-4 below a floor of max(1e-3, mu fn dt / m = 0.5 x 10 x 1e-2 / 1 = 0.05): viscous,
  // mu fn v / 0.05
  const ContactForce creep = penalty_contact(10.0, 0.0, 0.0, {0.0, 1e-4, 0.0}, 0.5, 1e-3, 1e-2, 1.0);
  EXPECT_NEAR(creep.ft.y, -5.0 * 1e-4 / 0.05, 1e-15);
}

TEST(PairSubsteps, LeastPointMassAddsTranslationAndRotationAtTheFarthestPoint)
{
  // unit cubes of mass 1 (I = 1/6) and 2 (I = 1/3), corners at sqrt(3)/2: 1 + 1/2 + (3/4) 6 + (3/4) 3
  const double r = std::sqrt(3.0) / 2.0;
  EXPECT_NEAR(point_inverse_mass(1.0, 1.0 / 6.0, r, 2.0, 1.0 / 3.0, r), 1.5 + 4.5 + 2.25, 1e-12);
}

TEST(PairSubsteps, EnoughThatThePairTurnsAtMostTheAngleASubstep)
{
  // k / m = 1e14 s^-2 on 4 points: omega = 2e7 s^-1
  EXPECT_EQ(pair_substeps(1e14, 4, 1e-9, 0.1, 1000), 1);     // 0.02 rad a step
  EXPECT_EQ(pair_substeps(1e14, 4, 1e-8, 0.1, 1000), 2);     // 0.2 rad: two of 0.1
  EXPECT_EQ(pair_substeps(1e14, 4, 1.2e-8, 0.1, 1000), 3);   // 0.24 rad: three of 0.08
  EXPECT_EQ(pair_substeps(1e14, 4, 1e-6, 0.1, 50), 50);      // 20 rad: capped
  EXPECT_EQ(pair_substeps(0.0, 4, 1e-6, 0.1, 50), 1);        // no spring
}

TEST(PairSubsteps, BodiesMayTouchOnlyIfTheirGapCloses)
{
  // radii 1 and 2, centroids 5 apart: a gap of 2, closed at 1 per unit time in 2
  EXPECT_FALSE(may_touch_within(5.0, 1.0, 2.0, 1.0, 1.9));
  EXPECT_TRUE(may_touch_within(5.0, 1.0, 2.0, 1.0, 2.0));
  EXPECT_TRUE(may_touch_within(2.5, 1.0, 2.0, 0.0, 0.0));    // already overlapping spheres
}
