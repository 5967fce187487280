#!/usr/bin/python3
"""Pair statistics and reorderings of a bdem packing file (io/packing.hpp format: a header line,
a `box` line, then one `x y z r` line per particle, SI units), for docs/performance.md.

Usage:
  bench/packing_pairs.py count PACKING SKIN_M
      pairs within r_i + r_j + SKIN_M (what a Verlet list of that skin holds, each pair once)
      and of those the overlapping ones (|x_i - x_j| < r_i + r_j)
  bench/packing_pairs.py reorder PACKING OUT morton|shuffle CELL_M
      writes the same particles in Morton order of cells of size CELL_M, or in a random order
      (seed 1)
"""
import collections
import random
import sys


def read(path):
    lines = open(path).read().splitlines()
    head = lines[:2]
    rows = [l for l in lines[2:] if l.strip()]
    return head, rows, [tuple(map(float, l.split())) for l in rows]


def count(path, skin):
    _, _, P = read(path)
    rmax = max(p[3] for p in P)
    h = 2 * rmax + skin
    grid = collections.defaultdict(list)
    key = lambda p: (int(p[0] // h), int(p[1] // h), int(p[2] // h))
    for i, p in enumerate(P):
        grid[key(p)].append(i)
    listed = touching = 0
    for i, p in enumerate(P):
        c = key(p)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for j in grid.get((c[0] + dx, c[1] + dy, c[2] + dz), ()):
                        if j <= i:
                            continue
                        q = P[j]
                        d2 = (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2
                        rs = p[3] + q[3]
                        listed += d2 < (rs + skin) ** 2
                        touching += d2 < rs * rs
    print(f"{len(P)} particles, {listed} pairs within r_i + r_j + {skin:g} m, {touching} overlapping "
          f"({touching / max(listed, 1):.3f} of them)")


def spread(v):
    v &= 0x3FF
    v = (v | (v << 16)) & 0x30000FF
    v = (v | (v << 8)) & 0x300F00F
    v = (v | (v << 4)) & 0x30C30C3
    return (v | (v << 2)) & 0x9249249


def reorder(path, out, how, cell):
    head, rows, P = read(path)
    order = list(range(len(P)))
    if how == "morton":
        order.sort(key=lambda i: spread(int(P[i][0] / cell)) | spread(int(P[i][1] / cell)) << 1 | spread(int(P[i][2] / cell)) << 2)
    elif how == "shuffle":
        random.Random(1).shuffle(order)
    else:
        sys.exit(f"packing_pairs.py: order '{how}'; valid: morton, shuffle")
    open(out, "w").write("\n".join(head + [rows[i] for i in order]) + "\n")


def main():
    a = sys.argv[1:]
    try:
        if len(a) == 3 and a[0] == "count":
            return count(a[1], float(a[2]))
        if len(a) == 5 and a[0] == "reorder":
            if not float(a[4]) > 0:
                sys.exit(f"packing_pairs.py: CELL_M = {a[4]}; valid: > 0 m")
            return reorder(a[1], a[2], a[3], float(a[4]))
    except (OSError, ValueError) as e:
        sys.exit(f"packing_pairs.py: {e}")
    sys.exit(__doc__)


if __name__ == "__main__":
    main()
