// bdem-test-group: scenes
// Rigidity of bonded bodies as central-force networks (generate/rigidity.hpp) and the stress-free
// bonds that make a stone rigid (StoneCrushParams::rigidify).
#include <bdem/core/parallel.hpp>
#include <bdem/generate/rigidity.hpp>
#include <bdem/scenes/stone_crushing.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

using V3 = Eigen::Vector3d;

namespace {

bdem::System<double> points(std::initializer_list<V3> xs, double r = 0.5) {
  bdem::System<double> s;
  for (const auto& x : xs) s.add(x, r, 1000.0);
  return s;
}

void bond(bdem::BondStore<double>& b, bdem::Index i, bdem::Index j) { b.add(i, j, 1.0, 0.0, 1.0, 1.0); }

/// Smallest eigenvalues of the bond stiffness matrix K = sum k n n^T (the bonds' own stiffness)
/// beyond the six rigid-body modes, relative to the largest: zero for a floppy body.
double seventh_relative_eigenvalue(const bdem::System<double>& s, const bdem::BondStore<double>& B) {
  const Eigen::Index n = Eigen::Index(3 * s.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t b = 0; b < B.size(); ++b) {
    if (!B.alive[b]) continue;
    const auto i = Eigen::Index(B.i[b]), j = Eigen::Index(B.j[b]);
    const V3 u = (s.x[j] - s.x[i]).normalized();
    const Eigen::Matrix3d kuu = double(B.stiffness[b]) * u * u.transpose();
    K.block<3, 3>(3 * i, 3 * i) += kuu;
    K.block<3, 3>(3 * j, 3 * j) += kuu;
    K.block<3, 3>(3 * i, 3 * j) -= kuu;
    K.block<3, 3>(3 * j, 3 * i) -= kuu;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(6) / es.eigenvalues()(n - 1);
}

}  // namespace

TEST_CASE("Floppy modes of small networks: exact counts, and where Maxwell's count is wrong", "[rigidity]") {
  // a triangle is rigid in 3D; two of its bonds leave one hinge
  auto tri = points({V3(0, 0, 0), V3(1, 0, 0), V3(0.3, 0.9, 0)});
  bdem::BondStore<double> b3;
  bond(b3, 0, 1);
  bond(b3, 1, 2);
  CHECK(bdem::floppy_modes(tri, b3) == 1);
  bond(b3, 0, 2);
  CHECK(bdem::floppy_modes(tri, b3) == 0);

  // tetrahedron: rigid with 6 bonds, one floppy mode with 5
  auto tet = points({V3(0, 0, 0), V3(1, 0, 0), V3(0.4, 0.9, 0), V3(0.3, 0.3, 0.8)});
  bdem::BondStore<double> b4;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if (!(i == 2 && j == 3)) bond(b4, i, j);
  CHECK(bdem::floppy_modes(tet, b4) == 1);
  bond(b4, 2, 3);
  CHECK(bdem::floppy_modes(tet, b4) == 0);

  // five points fully braced (10 bonds, one more than the 3 x 5 - 6 = 9 a rigid body needs) and
  // a sixth held by two bonds: Maxwell's count 3 x 6 - 6 - 12 = 0, yet one floppy mode (the
  // sixth point swings about the axis through its two partners)
  auto six = points({V3(0, 0, 0), V3(1, 0, 0), V3(0.4, 0.9, 0), V3(0.3, 0.3, 0.8), V3(0.8, 0.7, 0.6), V3(2, 0.1, 0.2)});
  bdem::BondStore<double> b6;
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) bond(b6, i, j);
  bond(b6, 1, 5);
  bond(b6, 4, 5);
  REQUIRE(3 * 6 - 6 - int(b6.size()) == 0);
  CHECK(bdem::floppy_modes(six, b6) == 1);
  // a broken bond no longer counts
  b6.alive[0] = 0;
  CHECK(bdem::floppy_modes(six, b6) == 1);  // the braced part had one redundant bond
  b6.alive[1] = 0;
  CHECK(bdem::floppy_modes(six, b6) == 2);
}

TEST_CASE("add_rigidity_bonds braces a floppy network with the shortest stress-free bonds", "[rigidity]") {
  // the six-point body above without its redundant bond and with its hinge
  auto six = points({V3(0, 0, 0), V3(1, 0, 0), V3(0.4, 0.9, 0), V3(0.3, 0.3, 0.8), V3(0.8, 0.7, 0.6), V3(1.7, 0.1, 0.2)});
  bdem::BondStore<double> B;
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) bond(B, i, j);
  bond(B, 1, 5);
  bond(B, 4, 5);
  const std::size_t before = B.size();
  const bdem::RigidityBondLaw law{60e9, 0.1, 20e6, 200e6};
  // gap limit too small: no candidate, nothing added, the mode stays
  {
    auto C = B;
    const auto rep = bdem::add_rigidity_bonds(six, C, law, 0.0);
    CHECK(rep.floppy_before == 1);
    CHECK(rep.added == 0);
    CHECK(rep.floppy_after == 1);
    CHECK(C.size() == before);
  }
  const auto rep = bdem::add_rigidity_bonds(six, B, law, 2.0);
  CHECK(rep.floppy_before == 1);
  CHECK(rep.floppy_after == 0);
  REQUIRE(rep.added == 1);
  REQUIRE(B.size() == before + 1);
  // the bond added is the closest unbonded pair (all radii equal: the shortest distance to point 5)
  double best = 1e9;
  bdem::Index bi = 0;
  for (bdem::Index i : {0, 2, 3})
    if ((six.x[5] - six.x[i]).norm() < best) {
      best = (six.x[5] - six.x[i]).norm();
      bi = i;
    }
  CHECK(B.i.back() == std::min<bdem::Index>(bi, 5));
  CHECK(B.j.back() == 5);
  // stress free: rest length = the distance now; existing bonds keep the touching distance
  REQUIRE(B.rest_length.size() == B.size());
  CHECK(B.rest_length.back() == Approx(best).epsilon(1e-14));
  CHECK(B.rest_length[0] == Approx(1.0));
  CHECK(rep.max_added_gap == Approx(best / 1.0 - 1).epsilon(1e-12));
  // the rock's bond law: k = E pi r_b^2 / (r_i + r_j), F = sigma pi r_b^2
  const double area = std::numbers::pi * 0.25;
  CHECK(B.stiffness.back() == Approx(60e9 * area / 1.0));
  CHECK(B.tensile_strength.back() == Approx(20e6 * area));
  CHECK(B.compressive_strength.back() == Approx(200e6 * area));
  CHECK(B.breakable.back() == 1);
  CHECK(bdem::floppy_modes(six, B) == 0);

  CHECK_THROWS_WITH(bdem::add_rigidity_bonds(six, B, law, -0.1), Catch::Contains("rigidity_max_gap"));
  auto bad = law;
  bad.modulus = 0;
  CHECK_THROWS_WITH(bdem::add_rigidity_bonds(six, B, bad, 0.5), Catch::Contains("bond_modulus"));
}

TEST_CASE("A cut stone has floppy modes, and rigidify removes them without prestressing it", "[rigidity][stone_crushing]") {
  bdem::ScopedThreads one(1);
  bdem::scenes::StoneCrushParams p;
  p.particles = 120;
  p.rock.packing_relax_steps = 500;
  p.rock.deflation_rounds = 3;
  std::mt19937_64 r1(11), r2(11);
  const auto plain = bdem::scenes::make_crush_stone(p, r1);
  p.rigidify = true;
  const auto rigid = bdem::scenes::make_crush_stone(p, r2);
  // same packing, cut and bonds; the rigidified stone has extra bonds at the end of its list
  REQUIRE(rigid.body.system.size() == plain.body.system.size());
  const std::size_t nb = plain.body.bonds.size();
  REQUIRE(rigid.body.bonds.size() == nb + rigid.rigidity.added);
  for (std::size_t b = 0; b < nb; ++b) {
    CHECK(rigid.body.bonds.i[b] == plain.body.bonds.i[b]);
    CHECK(rigid.body.bonds.j[b] == plain.body.bonds.j[b]);
  }
  const auto& X = rigid.body.system;
  const auto floppy = bdem::floppy_modes(plain.body.system, plain.body.bonds);
  INFO("particles " << X.size() << ", bonds " << nb << ", floppy " << floppy << ", added " << rigid.rigidity.added);
  CHECK(floppy > 0);  // a stone of ~120 particles cut from the packing is not rigid
  CHECK(plain.rigidity.added == 0);
  CHECK(rigid.rigidity.floppy_before == floppy);
  CHECK(rigid.rigidity.floppy_after == 0);
  CHECK(bdem::floppy_modes(X, rigid.body.bonds) == 0);
  CHECK(rigid.rigidity.added >= floppy);  // each added bond removes one mode at most
  CHECK(rigid.rigidity.max_added_gap <= p.rigidity_max_gap);
  CHECK(seventh_relative_eigenvalue(plain.body.system, plain.body.bonds) < 1e-9);
  CHECK(seventh_relative_eigenvalue(X, rigid.body.bonds) > 1e-9);
  // the added bonds join unbonded pairs across a gap and carry no force in the stone as made
  for (std::size_t b = nb; b < rigid.body.bonds.size(); ++b) {
    const auto i = rigid.body.bonds.i[b], j = rigid.body.bonds.j[b];
    const double d = (X.x[i] - X.x[j]).norm();
    CHECK(d >= X.radius[i] + X.radius[j]);
    CHECK(rigid.body.bonds.rest_length[b] == Approx(d).epsilon(1e-12));
    CHECK(rigid.body.bonds.group[b] == 0);
  }
}
