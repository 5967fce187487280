"""Uniaxial compression and direct tension strength of YADE's JCFpm on bdem's packing (docs/granite.md 4b):
does the peer model with the proportions of its own granite example (a large interaction range, cohesion 20 x
the tensile strength) give the UCS / tensile-strength ratio that bdem's shear bonds with the same proportions
do not?

Run in yade's batch mode, one OpenMP thread:
    yade -n -x -j1 yade_jcfpm_strength.py
with the environment
    YADE_PACKING     a packing of bdem's rock_test --save-packing (lines "x y z r", m; "box" line of the prism)
    YADE_TEST        compression or tension
    YADE_INTR        interaction range: pairs with centre distance < INTR (r_i + r_j) are bonded at the first
                     step (JCFpm's intRadius; bdem's --bond-gap is INTR - 1) (default 1.5)
    YADE_YOUNG       JCFpmMat.young, Pa (default 68e9)
    YADE_ALPHA       JCFpmMat.poisson, the shear / normal stiffness ratio (default 0.333)
    YADE_TENS        JCFpmMat.tensileStrength, Pa (default 8e6)
    YADE_COH         JCFpmMat.cohesion, Pa (default 160e6)
    YADE_FRICT       JCFpmMat.frictionAngle, deg (default 10)
    YADE_RATE        strain rate of the UniaxialStrainer, 1/s (default 10; sign from YADE_TEST)
    YADE_DAMPING     NewtonIntegrator.damping (default 0.4)
    YADE_BLOCK       1 (default): the end particles' lateral motion and rotation are blocked (glued grips);
                     0: free laterally (as bdem's frictionless platens in compression)
    YADE_OUT         result file (one key=value line), default yade_strength.txt
The defaults are the proportions of the granite example of YADE's JCFpm scripts (young 68 GPa, shear / normal
stiffness 0.333, tensile strength 8 MPa, cohesion 160 MPa, friction 10 deg, "needs K = 13" bonds per particle).
JCFpm's strengths are stresses over the area pi min(r_i, r_j)^2 of a bond, so the specimen strengths scale with
them; the ratio UCS / tension is what this script is for.

Loading: yade's UniaxialStrainer on the particles within 2.2 radii of the prism's two ends (utils.negPosExtremeIds),
moved along the long axis at the strain rate (both ends, symmetric), their rotations and lateral motion blocked
unless YADE_BLOCK=0.
Stress = the strainer's average end force / the prism's cross-section (the box's, not the convex hull's); the test
stops when the stress has fallen below 50 % of its largest value or at 2 % strain. Time step 0.5 x
utils.PWaveTimeStep() (yade's usual choice). Output: peak stress (Pa, positive), strain at the peak, secant modulus
at half the peak, the bonds per particle at the start, cohesive bonds broken at the peak and at the end, steps.
"""
import math
import os
import sys

from yade import O, utils  # noqa: E402
from yade.wrapper import (JCFpmMat, ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, InteractionLoop,  # noqa: E402
                          Ig2_Sphere_Sphere_ScGeom, Ip2_JCFpmMat_JCFpmMat_JCFpmPhys,
                          Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM, UniaxialStrainer, NewtonIntegrator)


def env(name, default, lo, hi):
    """A number from the environment, in [lo, hi], or exit naming the variable and its range."""
    raw = os.environ.get(name, str(default))
    try:
        v = float(raw)
    except ValueError:
        v = float("nan")
    if not (lo <= v <= hi):
        sys.exit("yade_jcfpm_strength: %s = %r; valid: a number in [%g, %g]" % (name, raw, lo, hi))
    return v


packing = os.environ.get("YADE_PACKING", "")
if not os.path.isfile(packing):
    sys.exit("yade_jcfpm_strength: YADE_PACKING = %r is not a file (a packing of rock_test --save-packing)" % packing)
test = os.environ.get("YADE_TEST", "compression")
if test not in ("compression", "tension"):
    sys.exit("yade_jcfpm_strength: YADE_TEST must be compression or tension")
intr = env("YADE_INTR", 1.5, 1.0, 3.0)
rate = env("YADE_RATE", 10.0, 1e-6, 1e4)
damping = env("YADE_DAMPING", 0.4, 0.0, 0.99)
if os.environ.get("YADE_BLOCK", "1") not in ("0", "1"):
    sys.exit("yade_jcfpm_strength: YADE_BLOCK must be 0 or 1")
block = os.environ.get("YADE_BLOCK", "1") == "1"
young = env("YADE_YOUNG", 68e9, 1.0, 1e13)
alpha = env("YADE_ALPHA", 0.333, 0.0, 10.0)
tens = env("YADE_TENS", 8e6, 0.0, 1e12)
coh = env("YADE_COH", 160e6, 0.0, 1e12)
frict = env("YADE_FRICT", 10.0, 0.0, 89.0)
out_file = os.environ.get("YADE_OUT", "yade_strength.txt")

box = None
spheres = []
with open(packing) as f:
    for line in f:
        w = line.split()
        if not w or w[0].startswith("#"):
            continue
        if w[0] == "box":
            box = [float(v) for v in w[1:7]]
            continue
        spheres.append(tuple(float(v) for v in w[:4]))
if box is None or not spheres:
    sys.exit("yade_jcfpm_strength: %s is not a packing of rock_test --save-packing" % packing)
lo, hi = box[:3], box[3:]
dims = [hi[d] - lo[d] for d in range(3)]
axis = dims.index(max(dims))
area = 1.0
for d in range(3):
    if d != axis:
        area *= dims[d]

mat = O.materials.append(JCFpmMat(type=1, young=young, poisson=alpha, tensileStrength=tens, cohesion=coh,
                                  frictionAngle=math.radians(frict), density=2650.0))
O.bodies.append([utils.sphere((x, y, z), r, material=mat) for (x, y, z, r) in spheres])
n = len(spheres)
neg_ids, pos_ids = utils.negPosExtremeIds(axis=axis, distFactor=2.2)

aabb = Bo1_Sphere_Aabb(aabbEnlargeFactor=intr)
geom = Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=intr)
strainer = UniaxialStrainer(strainRate=(rate if test == "tension" else -rate), axis=axis, asymmetry=0,
                            posIds=pos_ids, negIds=neg_ids, crossSectionArea=area, blockDisplacements=block,
                            blockRotations=block, setSpeeds=True, stopStrain=1.0, dead=True)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([aabb]),
    InteractionLoop([geom], [Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=1)],
                    [Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(recordCracks=False)]),
    strainer,
    NewtonIntegrator(damping=damping),
]
O.dt = 0.5 * utils.PWaveTimeStep()

O.step()  # the bonds: every pair within the interaction range becomes cohesive
aabb.aabbEnlargeFactor = 1.0
geom.interactionDetectionFactor = 1.0


def cohesive():
    return sum(1 for i in O.interactions if i.isReal and i.phys.isCohesive)


bonds0 = cohesive()
strainer.dead = False
peak, peak_strain, peak_bonds = 0.0, 0.0, bonds0
curve = []
step = 0
while True:
    O.run(50, True)
    step += 50
    s = abs(strainer.avgStress)
    e = abs(strainer.strain)
    curve.append((e, s))
    if s > peak:
        peak, peak_strain = s, e
        peak_bonds = cohesive()
    if (peak > 0 and s < 0.5 * peak and e > peak_strain) or e > 0.02:
        break
bonds_end = cohesive()
half = [c for c in curve if c[1] >= 0.5 * peak]
e_half, s_half = half[0] if half else (0.0, 0.0)
modulus = s_half / e_half if e_half > 0 else 0.0
line = ("code=yade model=JCFpm test=%s particles=%d intr=%g bonds_per_particle=%.3f peak_stress_pa=%.6g "
        "strain_at_peak=%.6g secant_modulus_pa=%.6g bonds_broken_at_peak=%d bonds_broken_end=%d steps=%d dt=%.6g "
        "rate=%g damping=%g block=%d area_m2=%.6g" % (test, n, intr, 2.0 * bonds0 / n, peak, peak_strain, modulus,
                                                        bonds0 - peak_bonds, bonds0 - bonds_end, step, O.dt, rate, damping,
                                                        int(block), area))
with open(out_file + ".tmp", "w") as f:  # whole or not at all
    f.write(line + "\n")
os.replace(out_file + ".tmp", out_file)
print(line)
