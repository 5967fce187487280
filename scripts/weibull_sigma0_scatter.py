#!/usr/bin/env python3
"""Sampling scatter of the least-squares Weibull scale (seed Eq. 5 as in analysis/weibull.hpp:
survival P_s = 1 - k/(M+1), regression of ln(ln(1/P_s)) on ln(stress)) for M samples of a Weibull
distribution of modulus m and scale 1, over R replicate sets (docs/single-stone.md).

  python3 scripts/weibull_sigma0_scatter.py [M=20] [m=2.3] [R=20000] [SEED=1]
"""
import math
import random
import sys


def main(argv):
    M = int(argv[1]) if len(argv) > 1 else 20
    m = float(argv[2]) if len(argv) > 2 else 2.3
    R = int(argv[3]) if len(argv) > 3 else 20000
    random.seed(int(argv[4]) if len(argv) > 4 else 1)
    Y = [math.log(math.log(1 / (1 - (k + 1) / (M + 1)))) for k in range(M)]
    my = sum(Y) / M
    est = []
    for _ in range(R):
        X = [math.log(v) for v in sorted(random.weibullvariate(1.0, m) for _ in range(M))]
        mx = sum(X) / M
        slope = sum((a - mx) * (c - my) for a, c in zip(X, Y)) / sum((a - mx) ** 2 for a in X)
        est.append(math.exp(mx - my / slope))
    est.sort()
    sd = (sum((e - 1) ** 2 for e in est) / R) ** 0.5
    print(f"M={M} m={m} R={R}: sigma0 estimate / true: sd {sd:.4f}, 5 % {est[int(0.05 * R)]:.3f}, 95 % {est[int(0.95 * R)]:.3f}")


if __name__ == "__main__":
    main(sys.argv)
