#include <bdem/bdem.hpp>
#include <bdem/scenes/oedometer.hpp>
#include <cstdio>
#include <Eigen/SVD>
using namespace bdem;
using namespace bdem::scenes;
int main(int argc, char** argv) {
  auto [a, stage] = load_oedometer_assembly(argv[1]);
  OedometerParams p;
  const int mode = argc > 2 ? std::atoi(argv[2]) : 0;
  const RockParams& rp = p.stone.rock;
  const double e = restitution_from_damping_ratio(rp.damping_ratio);
  const double kc = a.mean_bond_stiffness, kw = rp.platen_stiffness_factor * kc;
  typename StoneCrushConfig<double>::integrator integ{};
  integ.eta = argc > 3 ? std::atof(argv[3]) : 0;
  Gravity<double> g; g.g = Vec3<double>(0, 0, -9.81);
  System<double> sys = a.system;
  for (auto& v : sys.v) v.setZero();
  OedometerSim sim(std::move(sys), {.neighbor = HalfVerletList<double>(0.4 * a.mean_radius), .contact = {kc, e},
      .walls = bdem::scenes::detail::oedometer_box(a, kw, e), .body_force = g, .integrator = integ, .bonds = a.bonds,
      .failure = ProgressiveFailure<double>(rp.alpha, rp.b)});
  sim.set_max_contacts(rp.max_contacts);
  double dt = 0.5 * sim.critical_time_step();
  sim.set_time_step(dt);
  auto& W = sim.walls();
  std::size_t lid = W.find("zmax"), fl = W.find("zmin");
  const auto& X = sim.system();
  double M = 0; for (auto m : X.mass) M += m;
  // count intra-stone unbonded overlapping pairs
  {
    std::size_t n = 0; double worst = 0;
    for (std::size_t i = 0; i < X.size(); ++i) for (std::size_t j = i + 1; j < X.size(); ++j) {
      if (a.stone_of[i] != a.stone_of[j]) continue;
      double d = (X.x[i] - X.x[j]).norm(), ov = X.radius[i] + X.radius[j] - d;
      if (ov <= 0) continue;
      bool bonded = false;
      for (std::size_t b = 0; b < a.bonds.size(); ++b) if ((a.bonds.i[b] == i && a.bonds.j[b] == j) || (a.bonds.i[b] == j && a.bonds.j[b] == i)) bonded = true;
      if (!bonded) { ++n; worst = std::max(worst, ov / X.radius[i]); }
    }
    std::printf("intra-stone unbonded overlapping pairs: %zu, worst overlap/r %.3e\n", n, worst);
  }
  std::printf("dt %.3e, mass %.3f kg, lid %.6f\n", dt, M, W[lid].point.z());
  auto stone_report = [&](const char* when) {
    int ns = a.stone_volume.size();
    std::vector<int> cs(ns, 0), cw(ns, 0); std::vector<double> fz(ns, 0); std::vector<Vec3<double>> c(ns, Vec3<double>::Zero()); std::vector<double> m(ns,0);
    for (std::size_t i = 0; i < X.size(); ++i) {
      int si = a.stone_of[i]; c[si] += X.mass[i]*X.x[i]; m[si] += X.mass[i];
      for (std::size_t j = 0; j < X.size(); ++j) if (a.stone_of[j] != si && (X.x[i]-X.x[j]).norm() < X.radius[i]+X.radius[j]) cs[si]++;
      for (std::size_t w = 0; w < W.size(); ++w) if (W.touches(w, X.x[i], X.radius[i])) cw[si]++;
    }
    for (int q = 0; q < ns; ++q) std::printf("%s stone %d: sphere contacts with other stones %d, wall contacts %d, CoM %.6f %.6f %.6f\n", when, q, cs[q], cw[q], c[q].x()/m[q], c[q].y()/m[q], c[q].z()/m[q]);
  };
  stone_report("start");
  const std::vector<Vec3<double>> x0(X.x.begin(), X.x.end());
  OedometerParams pq; 
  auto pp = bdem::scenes::detail::lid_piston(pq, a, kw, dt, 0.0);
  StressPiston piston(lid, StressPath::ramp(a.converted_at_stress, (0.25e6 - a.converted_at_stress) / 2e-3, 0.25e6, 0.0), pp);
  const bool use_piston = mode == 1;
  if (use_piston) piston.update(sim);
  const int nsteps = argc > 4 ? std::atoi(argv[4]) : 4000;
  for (int k = 0; k <= nsteps; ++k) {
    if (k % (k < 40 ? 2 : nsteps / 20) == 0) {
      Vec3<double> P = Vec3<double>::Zero(); double cz = 0, vmax = 0; int nf = 0, nl = 0;
      for (std::size_t i = 0; i < X.size(); ++i) { P += X.mass[i] * X.v[i]; cz += X.mass[i] * X.x[i].z(); vmax = std::max(vmax, X.v[i].norm());
        nf += W.touches(fl, X.x[i], X.radius[i]); nl += W.touches(lid, X.x[i], X.radius[i]); }
      std::printf("k %5d t %.3e lid %.0f N (%d) floor %.0f N (%d) Pz %.4e vCoM %.4e zCoM %.8f vmax %.3e KE %.3e\n", k, sim.time(),
                  W[lid].normal_force(), nl, W[fl].normal_force(), nf, P.z(), P.z() / M, cz / M, vmax, sim.kinetic_energy());
    }
    sim.step();
    if (use_piston) piston.update(sim);
  }
  stone_report("end");
  {
    int ns = a.stone_volume.size();
    for (int q = 0; q < ns; ++q) {
      std::vector<std::size_t> idx; for (std::size_t i = 0; i < X.size(); ++i) if (a.stone_of[i] == q) idx.push_back(i);
      Eigen::Vector3d c0 = Eigen::Vector3d::Zero(), c1 = Eigen::Vector3d::Zero();
      for (auto i : idx) { c0 += x0[i]; c1 += X.x[i]; }
      c0 /= idx.size(); c1 /= idx.size();
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      for (auto i : idx) H += (x0[i] - c0) * (X.x[i] - c1).transpose();
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d R = svd.matrixV() * svd.matrixU().transpose();
      if (R.determinant() < 0) { Eigen::Matrix3d V = svd.matrixV(); V.col(2) *= -1; R = V * svd.matrixU().transpose(); }
      double rms = 0, mx = 0, disp = 0;
      for (auto i : idx) { double d = (R * (x0[i] - c0) + c1 - X.x[i]).norm(); rms += d * d; mx = std::max(mx, d); disp = std::max(disp, (X.x[i] - x0[i]).norm()); }
      std::printf("stone %d: rigid-fit residual rms %.3e m max %.3e m; largest particle displacement %.3e m; CoM moved %.3e m\n", q, std::sqrt(rms / idx.size()), mx, disp, (c1 - c0).norm());
    }
  }
  for (std::size_t i = 0; i < X.size(); ++i) if (W.touches(lid, X.x[i], X.radius[i])) {
    std::printf("lid particle %zu stone %d bonds %d x %.5f %.5f %.5f r %.5f v %.4e %.4e %.4e\n", i, a.stone_of[i], int(sim.bonds().count(Index(i))), X.x[i].x(), X.x[i].y(), X.x[i].z(), X.radius[i], X.v[i].x(), X.v[i].y(), X.v[i].z());
    for (std::size_t j = 0; j < X.size(); ++j) if (j != i && (X.x[i]-X.x[j]).norm() < X.radius[i]+X.radius[j]) std::printf("   touches %zu stone %d\n", j, a.stone_of[j]);
  }
  std::printf("lid z %.6f v %.4e\n", W[lid].point.z(), piston.velocity());
  {
    const auto& B = sim.bonds();
    std::vector<std::pair<double,int>> sp;
    for (std::size_t i = 0; i < X.size(); ++i) sp.push_back({X.v[i].norm(), int(i)});
    std::sort(sp.rbegin(), sp.rend());
    for (int q = 0; q < 12; ++q) { int i = sp[q].second; std::printf("fast particle %d v %.3e bonds %d stone %d\n", i, sp[q].first, int(B.count(Index(i))), a.stone_of[i]); }
    std::vector<int> hist(20, 0);
    for (std::size_t i = 0; i < X.size(); ++i) hist[std::min(19, int(B.count(Index(i))))]++;
    for (int q = 0; q < 10; ++q) std::printf("bonds %d: %d particles\n", q, hist[q]);
    int ns = a.stone_volume.size();
    std::vector<Vec3<double>> P(ns, Vec3<double>::Zero()); std::vector<double> m(ns, 0), ke(ns, 0);
    for (std::size_t i = 0; i < X.size(); ++i) { P[a.stone_of[i]] += X.mass[i] * X.v[i]; m[a.stone_of[i]] += X.mass[i]; ke[a.stone_of[i]] += 0.5 * X.mass[i] * X.v[i].squaredNorm(); }
    for (int s = 0; s < ns; ++s) std::printf("stone %d: vCoM %.3e, KE %.3e, KE of CoM %.3e\n", s, (P[s] / m[s]).norm(), ke[s], 0.5 * P[s].squaredNorm() / m[s]);
  }
}
