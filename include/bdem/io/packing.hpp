#pragma once
// Plain-text packing files, shared with the peer-code comparison scripts in bench/peers:
//
//   # bdem packing v1
//   box XMIN YMIN ZMIN XMAX YMAX ZMAX        (m)
//   x y z r                                  (m, one line per particle)
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>
#include <bdem/io/atomic_file.hpp>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace bdem::io {

struct Packing {
  Eigen::Vector3d box_lo = Eigen::Vector3d::Zero(), box_hi = Eigen::Vector3d::Zero();  ///< m
  std::vector<Eigen::Vector3d> x;  ///< centres, m
  std::vector<double> r;           ///< radii, m
};

inline void write_packing(const std::filesystem::path& file, const Packing& p) {
  write_file_atomically(file, [&](std::ostream& os) {
    os.precision(17);
    os << "# bdem packing v1\n";
    os << "box " << p.box_lo.x() << ' ' << p.box_lo.y() << ' ' << p.box_lo.z() << ' ' << p.box_hi.x() << ' '
       << p.box_hi.y() << ' ' << p.box_hi.z() << '\n';
    for (std::size_t i = 0; i < p.x.size(); ++i)
      os << p.x[i].x() << ' ' << p.x[i].y() << ' ' << p.x[i].z() << ' ' << p.r[i] << '\n';
  });
}

inline Packing read_packing(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read packing file '" + file.string() + "'");
  std::string line;
  if (!std::getline(in, line) || line.rfind("# bdem packing v1", 0) != 0)
    throw Error("packing file '" + file.string() + "': first line must be '# bdem packing v1'");
  Packing p;
  std::string word;
  if (!std::getline(in, line)) throw Error("packing file '" + file.string() + "': missing 'box' line");
  {
    std::istringstream ls(line);
    ls >> word >> p.box_lo.x() >> p.box_lo.y() >> p.box_lo.z() >> p.box_hi.x() >> p.box_hi.y() >> p.box_hi.z();
    if (word != "box" || !ls) throw Error("packing file '" + file.string() + "': malformed 'box' line");
  }
  std::size_t lineno = 2;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    Eigen::Vector3d x;
    double r;
    ls >> x.x() >> x.y() >> x.z() >> r;
    if (!ls || !x.allFinite() || !(r > 0))
      throw Error("packing file '" + file.string() + "' line " + std::to_string(lineno) +
                  ": expected 'x y z r' with finite coordinates and r > 0 (m)");
    p.x.push_back(x);
    p.r.push_back(r);
  }
  return p;
}

}  // namespace bdem::io
