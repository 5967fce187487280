#!/usr/bin/env python3
"""Generate a dense, overlap-free lattice packing of N monodisperse spheres in a
closed box, written in the bdem packing v1 format (see packing_io.py).

This is a stand-in for a *settled* packing (bdem's `build/examples/settle
--save-packing FILE` will provide a real random settled one); every script in
bench/peers/ accepts any packing file in the same format.

Arrangement (default --lattice fcc --gap 0 --jitter 0):
  * Face-centred cubic, built on a cubic grid of step h = s/sqrt(2) with the
    sites (i, j, k) where i + j + k is even, s = d * (1 + gap) the
    nearest-neighbour distance, d = 2 r.  With gap = 0 every particle touches
    its (up to) 12 neighbours with zero overlap: r_i + r_j - |x_i - x_j| = 0 to
    rounding.  Layers are horizontal (z), each particle of layer k >= 1 rests in
    the square pocket of 4 particles of layer k - 1, so the arrangement is a
    stable equilibrium under gravity even without friction: a crystalline
    "settled" box.  Packing fraction ~0.70 including wall effects (ideal FCC:
    0.7405); a random settled frictionless pack is ~0.64 with ~6 contacts per
    particle, so this is a somewhat *denser*, more contact-rich scene.
  * --lattice sc: simple cubic, step h = s, 6 contacts per particle, packing
    fraction ~0.52.  Columns are stacked vertically, which is only a marginally
    stable equilibrium; use it for neighbour-count sensitivity tests only.
  * Footprint nx = ny chosen so that the box is roughly a cube; layers are
    filled bottom-up, row by row, so the top layer may be partial.
  * Box "just big enough": the bottom particles and the side particles touch
    the walls (centre at distance r from the wall), and the top wall touches the
    highest layer.  With --jitter J each coordinate is displaced uniformly in
    [-J d, +J d]; the box grows by J d on every side so no particle overlaps a
    wall, and J <= gap / (2 sqrt 3) is enforced so that no two particles can
    overlap (each pair's distance changes by at most 2 sqrt(3) J d).
    NOTE: any gap makes the packing *not* settled: upper layers fall by up to
    (layers x gap x d) and hit the ones below.

Usage:
  make_packing.py N OUT.txt [--lattice fcc|sc] [--radius 0.001]
                  [--gap 0.0] [--jitter 0.0] [--seed 1] [--check]
"""

import argparse
import math
import os
import random
import sys

sys.dont_write_bytecode = True  # keep __pycache__ out of the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from packing_io import write_packing, packing_stats  # noqa: E402


def lattice_sites(n_target, lattice, n_side):
    """Yield integer sites (i, j, k), bottom layer first, until n_target are produced."""
    count = 0
    k = 0
    while True:
        for j in range(n_side):
            for i in range(n_side):
                if lattice == "fcc" and (i + j + k) % 2:
                    continue
                yield (i, j, k)
                count += 1
                if count == n_target:
                    return
        k += 1


def make(n, lattice="fcc", radius=1e-3, gap=0.0, jitter=0.0, seed=1):
    if n < 1:
        raise ValueError("N must be >= 1")
    d = 2.0 * radius
    s = d * (1.0 + gap)                       # nearest-neighbour centre distance
    if lattice == "fcc":
        h = s / math.sqrt(2.0)                # cubic grid step, sites with i+j+k even
        n_side = max(2, math.ceil((2.0 * n) ** (1.0 / 3.0)))
    elif lattice == "sc":
        h = s
        n_side = max(1, math.ceil(n ** (1.0 / 3.0)))
    else:
        raise ValueError("lattice must be fcc or sc")
    if jitter < 0 or gap < 0:
        raise ValueError("gap and jitter must be >= 0")
    if jitter > gap / (2.0 * math.sqrt(3.0)) * (1.0 + 1e-12):
        raise ValueError("jitter %g > gap/(2*sqrt(3)) = %g: particles could overlap"
                         % (jitter, gap / (2.0 * math.sqrt(3.0))))
    margin = jitter * d
    rng = random.Random(seed)
    sites = list(lattice_sites(n, lattice, n_side))
    kmax = max(k for (_, _, k) in sites)
    lo = 0.0
    parts = []
    for (i, j, k) in sites:
        x = lo + margin + radius + i * h
        y = lo + margin + radius + j * h
        z = lo + margin + radius + k * h
        if jitter > 0.0:
            x += rng.uniform(-margin, margin)
            y += rng.uniform(-margin, margin)
            z += rng.uniform(-margin, margin)
        parts.append((x, y, z, radius))
    side = 2.0 * (margin + radius) + (n_side - 1) * h
    height = 2.0 * (margin + radius) + kmax * h
    box = (lo, lo, lo, lo + side, lo + side, lo + height)
    return box, parts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("n", type=int, help="number of particles")
    ap.add_argument("out", help="output packing file")
    ap.add_argument("--lattice", choices=("fcc", "sc"), default="fcc")
    ap.add_argument("--radius", type=float, default=1e-3, help="sphere radius [m] (default 1e-3)")
    ap.add_argument("--gap", type=float, default=0.0,
                    help="extra nearest-neighbour spacing as a fraction of d (default 0: touching)")
    ap.add_argument("--jitter", type=float, default=0.0,
                    help="uniform displacement amplitude per coordinate as a fraction of d "
                         "(must be <= gap/(2*sqrt(3)); default 0)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--check", action="store_true", help="also compute the max pair overlap (slower)")
    a = ap.parse_args(argv)
    try:
        box, parts = make(a.n, a.lattice, a.radius, a.gap, a.jitter, a.seed)
    except ValueError as e:
        ap.error(str(e))
    write_packing(a.out, box, parts)
    st = packing_stats(box, parts, check_overlaps=a.check)
    print("wrote %s: lattice=%s gap=%g jitter=%g box=[%s] %s" % (
        a.out, a.lattice, a.gap, a.jitter, " ".join("%.6g" % v for v in box),
        " ".join("%s=%.6g" % kv for kv in st.items())))


if __name__ == "__main__":
    main()
