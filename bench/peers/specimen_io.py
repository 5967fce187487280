"""Reader for the bonded-specimen file that bench/bench_kernels writes (BDEM_BENCH_SPECIMEN_OUT).

The state of bdem's uniaxial test (scenes/rock_test.hpp) at the start of loading, SI units:

    # bdem bonded specimen v1
    time_step DT                 s
    density RHO                  kg/m^3
    platen_bottom_z Z0           m (plane normal +z)
    platen_top_z Z1              m (plane normal -z)
    platen_velocity V            m/s, the top platen moves down at V
    platen_stiffness KW          N/m
    contact_stiffness KC         N/m (unbonded pairs)
    contact_restitution E        (unbonded pairs and platens)
    skin S                       m, Verlet skin of bdem's neighbour list
    particles N
    x y z r vx vy vz             (N lines)
    bonds M  # comment
    i j k c rest tensile compressive breakable    (M lines: N/m, N s/m, m, N, N, 0/1)

Standard library only.
"""

MAGIC = "# bdem bonded specimen v1"
SCALARS = ("time_step", "density", "platen_bottom_z", "platen_top_z", "platen_velocity",
           "platen_stiffness", "contact_stiffness", "contact_restitution", "skin")


class SpecimenError(ValueError):
    pass


def read_specimen(path):
    """Return a dict with the scalars above, 'particles' (list of 7-tuples) and 'bonds'
    (list of (i, j, k, c, rest, tensile, compressive, breakable))."""
    with open(path) as f:
        lines = f.read().splitlines()
    if not lines or lines[0].strip() != MAGIC:
        raise SpecimenError("%s: first line must be %r" % (path, MAGIC))
    out = {}
    k = 1
    while k < len(lines) and lines[k].split()[0] in SCALARS:
        key, val = lines[k].split()[:2]
        out[key] = float(val)
        k += 1
    missing = [s for s in SCALARS if s not in out]
    if missing:
        raise SpecimenError("%s: missing %s" % (path, ", ".join(missing)))
    head = lines[k].split()
    if head[0] != "particles":
        raise SpecimenError("%s line %d: expected 'particles N'" % (path, k + 1))
    n = int(head[1])
    out["particles"] = [tuple(float(v) for v in lines[k + 1 + p].split()[:7]) for p in range(n)]
    k += 1 + n
    head = lines[k].split()
    if head[0] != "bonds":
        raise SpecimenError("%s line %d: expected 'bonds M'" % (path, k + 1))
    m = int(head[1])
    bonds = []
    for b in range(m):
        w = lines[k + 1 + b].split()
        bonds.append((int(w[0]), int(w[1])) + tuple(float(v) for v in w[2:7]) + (int(w[7]),))
    out["bonds"] = bonds
    for (x, y, z, r, *_v) in out["particles"]:
        if not r > 0:
            raise SpecimenError("%s: a particle has radius %g <= 0 m" % (path, r))
    for b in bonds:
        if not (0 <= b[0] < n and 0 <= b[1] < n):
            raise SpecimenError("%s: bond %s refers to a particle beyond %d" % (path, b[:2], n))
    return out
