// Yield analysis of a finished oedometer run again, from its loading.csv and summary.json, with
// other yield windows (OedometerParams::yield_window; docs/oedometer.md, "The yield criterion and
// the slips") and either stress signal (docs/oedometer.md, "The yield and the sample interval").
// By default the definition of the runs since 2026-12-24 (sixteenth session): the filtered lid
// stress (column stress_filtered_pa), crossings interpolated. --instantaneous: the instantaneous
// lid stress at the first sample past each level, the definition before it; with window 1 it
// must give the summary's yield_stress_pa of a run before the window existed, with window 5 that
// of a run before the sixteenth session (printed beside it as a check).
//
//   reanalyse_yield OUT [--instantaneous] [window ...]     (default windows: 1 5)
//
// Diagnostic: no checks of the arguments beyond the files being there.
#include <bdem/scenes/oedometer.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
std::string slurp(const std::string& path) {
  std::ifstream f(path);
  if (!f) {
    std::fprintf(stderr, "cannot read %s\n", path.c_str());
    std::exit(1);
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
// the text after "key": in a flat JSON object ("" if absent)
std::string json_value(const std::string& js, const std::string& key) {
  const auto at = js.find("\"" + key + "\":");
  if (at == std::string::npos) return "";
  auto b = js.find_first_not_of(" ", at + key.size() + 3);
  auto e = js.find_first_of(",\n}", b);
  std::string v = js.substr(b, e - b);
  if (!v.empty() && v.front() == '"') v = v.substr(1, v.size() - 2);
  return v;
}
double json_number(const std::string& js, const std::string& key, double fallback) {
  const std::string v = json_value(js, key);
  return v.empty() ? fallback : std::stod(v);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: reanalyse_yield OUT [--instantaneous] [window ...]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const std::string js = slurp(dir + "/summary.json");
  std::istringstream csv(slurp(dir + "/loading.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> head;
  {
    std::istringstream h(line);
    for (std::string c; std::getline(h, c, ',');) head.push_back(c);
  }
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return i;
    std::fprintf(stderr, "no column %s in loading.csv\n", name.c_str());
    std::exit(1);
  };
  const std::size_t cs = column("stress_pa"), ce = column("strain");
  // stress_filtered_pa: every loading.csv since 2026-12-13 has it
  const std::size_t cf = column("stress_filtered_pa");
  std::vector<bdem::scenes::OedometerSample> samples;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::istringstream r(line);
    for (std::string c; std::getline(r, c, ',');) f.push_back(c);
    if (f.size() <= std::max({cs, ce, cf})) continue;
    bdem::scenes::OedometerSample s;
    s.stress = std::stod(f[cs]);
    s.stress_filtered = std::stod(f[cf]);
    s.strain = std::stod(f[ce]);
    samples.push_back(s);
  }
  bdem::scenes::OedometerParams p;
  p.compaction_stress = json_number(js, "param_compaction_stress_pa", p.compaction_stress);
  p.max_stress = json_number(js, "param_max_stress_pa", p.max_stress);
  p.yield_factor = json_number(js, "param_yield_factor", p.yield_factor);
  p.yield_bins = int(json_number(js, "param_yield_bins", p.yield_bins));
  p.linear_auto = json_value(js, "param_linear_auto") != "false";
  p.linear_from = json_number(js, "param_linear_range_pa_from", p.linear_low());
  p.linear_to_fraction = json_number(js, "param_linear_range_pa_to", p.linear_high()) / p.max_stress;
  const bool by_strain = json_value(js, "stopped_by") == "max_strain";
  std::vector<int> windows;
  auto signal = bdem::scenes::YieldSignal::filtered_interpolated;
  for (int i = 2; i < argc; ++i) {
    if (std::string(argv[i]) == "--instantaneous") signal = bdem::scenes::YieldSignal::instantaneous_at_sample;
    else windows.push_back(std::stoi(argv[i]));
  }
  if (windows.empty()) windows = {1, 5};
  std::printf("%s (%s stress): %zu samples, stopped by %s, summary yield_stress_pa %s, collapse target %s Pa (measured %s Pa)\n", dir.c_str(),
              signal == bdem::scenes::YieldSignal::filtered_interpolated ? "filtered" : "instantaneous", samples.size(), json_value(js, "stopped_by").c_str(), json_value(js, "yield_stress_pa").c_str(),
              json_value(js, "collapse_target_stress_pa").c_str(), json_value(js, "collapse_stress_pa").c_str());
  for (const int w : windows) {
    p.yield_window = w;
    const auto y = bdem::scenes::analyse_yield(p, samples, by_strain, signal);
    std::printf("  window %d: yielded %s, yield %.6g Pa, strain %.6g, linear range %.6g - %.6g Pa, C_lin %.6g 1/Pa\n", w,
                y.yielded ? "yes" : "no", y.stress, y.strain, y.linear_from, y.linear_to, y.linear_compliance);
  }
  return 0;
}
