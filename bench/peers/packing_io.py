"""Reader/writer for the bdem packing text format (v1), standard library only.

Format (all lengths in metres):

    # bdem packing v1
    box XMIN YMIN ZMIN XMAX YMAX ZMAX
    x y z r
    x y z r
    ...

One line per particle, numbers written with %.17g so that a write/read round
trip is bit-exact.  Blank lines and further lines starting with '#' after the
header are ignored by the reader (so tools may add comments), but writers in
this directory never emit them.
"""

import math

MAGIC = "# bdem packing v1"


class PackingError(ValueError):
    pass


def write_packing(path, box, particles):
    """box = (xmin, ymin, zmin, xmax, ymax, zmax); particles = iterable of (x, y, z, r)."""
    with open(path, "w") as f:
        f.write(MAGIC + "\n")
        f.write("box " + " ".join("%.17g" % v for v in box) + "\n")
        for (x, y, z, r) in particles:
            f.write("%.17g %.17g %.17g %.17g\n" % (x, y, z, r))


def read_packing(path):
    """Return (box, particles) with box a 6-tuple and particles a list of 4-tuples."""
    with open(path) as f:
        first = f.readline().rstrip("\r\n")
        if first.strip() != MAGIC:
            raise PackingError("%s: first line must be %r, got %r" % (path, MAGIC, first))
        box = None
        particles = []
        for lineno, line in enumerate(f, start=2):
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            parts = s.split()
            if box is None:
                if parts[0] != "box" or len(parts) != 7:
                    raise PackingError("%s:%d: expected 'box XMIN YMIN ZMIN XMAX YMAX ZMAX'" % (path, lineno))
                box = tuple(float(v) for v in parts[1:])
                if not (box[0] < box[3] and box[1] < box[4] and box[2] < box[5]):
                    raise PackingError("%s:%d: empty box %r" % (path, lineno, box))
                continue
            if len(parts) != 4:
                raise PackingError("%s:%d: expected 'x y z r', got %r" % (path, lineno, s))
            x, y, z, r = (float(v) for v in parts)
            if not (r > 0.0) or not all(math.isfinite(v) for v in (x, y, z, r)):
                raise PackingError("%s:%d: bad particle %r" % (path, lineno, s))
            particles.append((x, y, z, r))
    if box is None:
        raise PackingError("%s: missing 'box' line" % path)
    if not particles:
        raise PackingError("%s: no particles" % path)
    return box, particles


def packing_stats(box, particles, check_overlaps=False):
    """Summary dict: count, radii, packing fraction, wall violations, optional max overlap."""
    xmin, ymin, zmin, xmax, ymax, zmax = box
    rs = [p[3] for p in particles]
    vol_box = (xmax - xmin) * (ymax - ymin) * (zmax - zmin)
    vol_p = sum(4.0 / 3.0 * math.pi * r ** 3 for r in rs)
    outside = 0          # centre outside the box (would be lost by LAMMPS)
    max_wall_overlap = 0.0
    for (x, y, z, r) in particles:
        if not (xmin <= x <= xmax and ymin <= y <= ymax and zmin <= z <= zmax):
            outside += 1
        for d in (x - xmin, xmax - x, y - ymin, ymax - y, z - zmin, zmax - z):
            max_wall_overlap = max(max_wall_overlap, r - d)
    st = {
        "particles": len(particles),
        "r_min": min(rs),
        "r_max": max(rs),
        "packing_fraction": vol_p / vol_box,
        "centres_outside_box": outside,
        "max_wall_overlap": max_wall_overlap,
        "z_top": max(p[2] + p[3] for p in particles),
    }
    if check_overlaps:
        st["max_pair_overlap"], st["pairs_in_contact"] = _max_pair_overlap(particles, 2.0 * max(rs))
    return st


def _max_pair_overlap(particles, cell):
    """Largest r_i + r_j - |x_i - x_j| over all pairs (cell list), and the number of
    pairs with |x_i - x_j| <= (r_i + r_j) * (1 + 1e-9) (touching or overlapping)."""
    grid = {}
    for idx, (x, y, z, r) in enumerate(particles):
        grid.setdefault((int(math.floor(x / cell)), int(math.floor(y / cell)),
                         int(math.floor(z / cell))), []).append(idx)
    worst = -math.inf
    contacts = 0
    offsets = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)]
    for (cx, cy, cz), members in grid.items():
        for (a, b, c) in offsets:
            other = grid.get((cx + a, cy + b, cz + c))
            if other is None:
                continue
            for i in members:
                xi, yi, zi, ri = particles[i]
                for j in other:
                    if j <= i:
                        continue
                    xj, yj, zj, rj = particles[j]
                    dist = math.sqrt((xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2)
                    ov = ri + rj - dist
                    if ov > worst:
                        worst = ov
                    if dist <= (ri + rj) * (1.0 + 1e-9):
                        contacts += 1
    return worst, contacts
