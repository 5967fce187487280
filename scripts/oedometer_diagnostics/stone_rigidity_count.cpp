#include <bdem/bdem.hpp>
#include <bdem/scenes/oedometer.hpp>
#include <cstdio>
#include <set>
using namespace bdem;
using namespace bdem::scenes;
int main(int argc, char** argv) {
  auto [a, stage] = load_oedometer_assembly(argv[1]);
  const auto& X = a.system;
  int ns = a.stone_volume.size();
  std::vector<int> N(ns, 0), B(ns, 0);
  std::set<std::pair<int,int>> bonded;
  for (std::size_t i = 0; i < X.size(); ++i) N[a.stone_of[i]]++;
  for (std::size_t b = 0; b < a.bonds.size(); ++b) { B[a.bonds.group[b]]++; bonded.insert({std::min(a.bonds.i[b], a.bonds.j[b]), std::max(a.bonds.i[b], a.bonds.j[b])}); }
  int floppy = 0;
  for (int s = 0; s < ns; ++s) { floppy += std::max(0, 3 * N[s] - 6 - B[s]); }
  std::printf("stones %d particles %zu bonds %zu, mean bonds per particle %.2f, sum over stones of max(0, 3N-6-B) = %d\n", ns, X.size(), a.bonds.size(), 2.0 * a.bonds.size() / X.size(), floppy);
  for (int s = 0; s < std::min(ns, 4); ++s) std::printf("  stone %d: N %d B %d 3N-6-B %d\n", s, N[s], B[s], 3 * N[s] - 6 - B[s]);
  // gaps of unbonded intra-stone neighbours (nearest unbonded neighbour per particle)
  std::vector<double> g;
  for (std::size_t i = 0; i < X.size(); ++i) {
    double best = 1e9;
    for (std::size_t j = 0; j < X.size(); ++j) {
      if (i == j || a.stone_of[i] != a.stone_of[j] || bonded.count({std::min(i, j), std::max(i, j)})) continue;
      best = std::min(best, ((X.x[i] - X.x[j]).norm() - X.radius[i] - X.radius[j]) / a.mean_radius);
    }
    g.push_back(best);
  }
  std::sort(g.begin(), g.end());
  std::printf("nearest unbonded same-stone neighbour gap / r_mean: min %.3g, 10%% %.3g, median %.3g, 90%% %.3g\n", g[0], g[g.size()/10], g[g.size()/2], g[g.size()*9/10]);
}
