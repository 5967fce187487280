// A downstream program using bdem.
// It also touches Eigen, Boost and OpenMP to check that bdem::bdem carries them.
#include <bdem/bdem.hpp>

#include <Eigen/Core>
#include <boost/version.hpp>
#include <omp.h>

#include <cstdio>
#include <cstring>

int main() {
  const Eigen::Vector3d v(1.0, 2.0, 2.0);
  std::printf("bdem %s (Eigen %d.%d.%d, Boost %d, OpenMP max threads %d), |v| = %g\n",
              bdem::version_string, EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
              EIGEN_MINOR_VERSION, BOOST_VERSION, omp_get_max_threads(), v.norm());
#ifdef BDEM_EXPECTED_VERSION
  if (std::strcmp(bdem::version_string, BDEM_EXPECTED_VERSION) != 0) {
    std::fprintf(stderr, "expected bdem %s, header says %s\n", BDEM_EXPECTED_VERSION,
                 bdem::version_string);
    return 1;
  }
#endif
  return v.norm() == 3.0 ? 0 : 1;
}
