"""Bonded uniaxial compression in YADE (JCFpm) on bdem's specimen (docs/performance.md, "Bonded specimen").

Run by run_yade.sh in yade's batch mode, one OpenMP thread:
    yade -n -x -j1 yade_jcfpm_ucs.py
with the environment
    YADE_SPECIMEN      bdem bonded specimen file (bench_kernels with BDEM_BENCH_SPECIMEN_OUT, specimen_io.py)
    YADE_STEPS         timed steps (default 2000)
    YADE_WARMUP        untimed loading steps before them (default 100)
    YADE_OUT           result file (one key=value line), default yade_result.txt in the working directory
    YADE_VERLET_DIST   InsertionSortCollider.verletDist in m (default: half of bdem's skin, see below)
    YADE_TARGET_INTERV InsertionSortCollider.targetInterv (default -1: fixed sweep length, as bdem's fixed skin;
                       yade's own default, 100, shrinks the bounds to what ~100 steps need)
    YADE_KS_RATIO      bond shear stiffness / bond normal stiffness (default 0: bdem's bonds are central springs)
    YADE_BOND_REST     "creation" (default): bond rest length = distance at the first step, stress free, as
                       ESyS-Particle's short bonds; "specimen": bdem's rest lengths from the file (bdem's prestress)
    YADE_DAMPING       NewtonIntegrator.damping (default 0: no numerical damping; JCFpm has no dashpots)
    YADE_ENGINE_TIMING 1: O.timingEnabled during the timed steps (yade's per-engine clocks; adds a little
                       overhead, for the breakdown only), reported as engine_<name>_seconds

Model (SI units throughout: m, kg, s, N, Pa):
- particles: yade spheres with bdem's positions, radii and velocities; JCFpmMat density = bdem's density, so the
  mass is rho 4/3 pi r^3 as in bdem.
- bonds: every bond of the specimen becomes one explicit interaction (utils.createInteraction), and only those:
  the material's tensileStrength and cohesion are 0, so JCFpm's Ip2 makes no pair cohesive by itself; the script
  then sets, per interaction, isCohesive = True, kn = bdem's bond k [N/m], FnMax = bdem's tensile strength [N]
  for breakable bonds (JCFpm breaks a bond when kn |D| > FnMax in tension, i.e. at the same force) and 0 for
  cluster bonds (JCFpm never breaks a bond with FnMax = 0 in tension), ks = YADE_KS_RATIO x kn, FsMax = 1e30 N
  and tanFrictionAngle = 0 (no Mohr-Coulomb shear failure). Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM
  reads kn, ks, FnMax, FsMax from the interaction at every step, so these per-bond values are what it computes.
- unbonded pairs: JCFpm contacts made by the collider, frictionless (frictionAngle 0), ks = 0 (poisson 0),
  kn = 2 E r1 r2 / (r1 + r2) from the material (the only way JCFpm gives it): young E = bdem's contact stiffness /
  r_mean, i.e. bdem's contact stiffness for two spheres of mean radius; contacts present at the start are set to
  bdem's contact stiffness exactly.
- platens: two yade Walls (planes z = platen_bottom_z, normal +z; z = platen_top_z, normal -z) with a JCFpm
  material of young 1e30 Pa unless bdem's platen stiffness needs a finite one: JCFpm's wall contact stiffness is
  2 E_w E r / (E_w + E), for a rigid wall 2 E r, bdem's platen stiffness (2 x contact stiffness) at r_mean;
  contacts present at the start get bdem's platen stiffness exactly. The top wall moves down at the platen
  velocity (its velocity, integrated by NewtonIntegrator; no Python in the loop).
- rest lengths: JCFpm takes an interaction's reference distance (initD) at the step it is created. Step 0 is an
  initialisation step: after it every particle and the top wall are put back to the specimen state, the
  reference of contacts and wall contacts is set to touching (initD = 0, force = k x overlap as in bdem, so the
  initial platen overlaps carry the same forces), and with YADE_BOND_REST=specimen the bonds' reference is set to
  bdem's rest length (initD = r1 + r2 - rest).
- time step: bdem's. Neighbour search: InsertionSortCollider; yade enlarges every bound by verletDist on each
  side and re-sorts when a body moved more than verletDist, so verletDist = skin / 2 lists the pairs bdem's
  Verlet list holds (gap < skin) and rebuilds at bdem's criterion (a displacement of half the skin).
Differences to bdem: JCFpm always evaluates the shear part of every interaction (incremental shear spring with
Mohr-Coulomb cap; here ks = 0 and no friction, so the shear force stays zero but is computed), torques, no dashpots
(bdem: bonds, contacts and platens are damped), no compressive bond failure (bdem has it), no progressive (Eq. 2-3)
strength reduction, contacts made during the run get the material's radius-dependent kn.

Timing: wall clock (time.perf_counter) around each of the STEPS timed O.step() calls after the warm-up (setup,
interaction creation, step 0 and the warm-up excluded); O.step() returns after one step (O.run(n,
True) costs about 40 ms of polling per call in this version, O.step() a few microseconds).
"""
import os
import statistics
import sys
import time

here = os.path.dirname(os.path.abspath(sys.argv[0])) if sys.argv and sys.argv[0] else os.getcwd()
sys.path.insert(0, os.environ.get("YADE_PEERS_DIR", here))
from specimen_io import read_specimen  # noqa: E402

from yade import O, utils  # noqa: E402
from yade.wrapper import (JCFpmMat, ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Wall_Aabb,  # noqa: E402
                          InteractionLoop, Ig2_Sphere_Sphere_ScGeom, Ig2_Wall_Sphere_ScGeom,
                          Ip2_JCFpmMat_JCFpmMat_JCFpmPhys, Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM,
                          NewtonIntegrator)

spec_file = os.environ["YADE_SPECIMEN"]
steps = int(os.environ.get("YADE_STEPS", "2000"))
warmup = int(os.environ.get("YADE_WARMUP", "100"))
out_file = os.environ.get("YADE_OUT", "yade_result.txt")
ks_ratio = float(os.environ.get("YADE_KS_RATIO", "0"))
bond_rest = os.environ.get("YADE_BOND_REST", "creation")
damping = float(os.environ.get("YADE_DAMPING", "0"))
target_interv = int(os.environ.get("YADE_TARGET_INTERV", "-1"))
if bond_rest not in ("creation", "specimen"):
    sys.exit("yade_jcfpm_ucs: YADE_BOND_REST must be creation or specimen")

t_read = time.perf_counter()


def note(msg):
    sys.stderr.write("yade_jcfpm_ucs: %.2f s: %s\n" % (time.perf_counter() - t_read, msg))
    sys.stderr.flush()


sp = read_specimen(spec_file)
parts, bonds = sp["particles"], sp["bonds"]
n = len(parts)
dt = sp["time_step"]
rho = sp["density"]
rmean = sum(p[3] for p in parts) / n
verlet = float(os.environ.get("YADE_VERLET_DIST", 0.5 * sp["skin"]))
z0, z1 = sp["platen_bottom_z"], sp["platen_top_z"]
kc, kw = sp["contact_stiffness"], sp["platen_stiffness"]

# sphere material: kn = 2 E r1 r2 / (r1 + r2) = kc for r1 = r2 = r_mean; no strength of its own (no automatic bonds)
e_sphere = kc / rmean
# wall material: kn = 2 E_w E r / (E_w + E) = kw at r_mean, E_w = kw E / (2 E r_mean - kw); rigid if that is not finite
den = 2.0 * e_sphere * rmean - kw
e_wall = kw * e_sphere / den if den > 1e-9 * kw else 1e30
sphere_mat = O.materials.append(JCFpmMat(young=e_sphere, poisson=0.0, frictionAngle=0.0, density=rho,
                                         tensileStrength=0.0, cohesion=0.0, label="rock"))
wall_mat = O.materials.append(JCFpmMat(young=e_wall, poisson=0.0, frictionAngle=0.0, density=rho,
                                       tensileStrength=0.0, cohesion=0.0, label="platen"))

law = Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(neverErase=False, recordCracks=False, recordMoments=False)
collider = InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=verlet, targetInterv=target_interv)
O.engines = [
    ForceResetter(),
    collider,
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                    [Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=1)],
                    [law]),
    NewtonIntegrator(damping=damping, gravity=(0, 0, 0)),
]
O.dt = dt

ids = O.bodies.append([utils.sphere((x, y, z), r, material=sphere_mat) for (x, y, z, r, vx, vy, vz) in parts])
assert ids == list(range(n)), "sphere ids must be the specimen's particle indices"
bottom = O.bodies.append(utils.wall(z0, axis=2, sense=1, material=wall_mat))
top = O.bodies.append(utils.wall(z1, axis=2, sense=-1, material=wall_mat))


def set_specimen_state():
    for pid, (x, y, z, r, vx, vy, vz) in enumerate(parts):
        st = O.bodies[pid].state
        st.pos = (x, y, z)
        st.vel = (vx, vy, vz)
        st.angVel = (0, 0, 0)
    O.bodies[top].state.pos = (0, 0, z1)
    O.bodies[top].state.vel = (0, 0, -sp["platen_velocity"])
    O.bodies[bottom].state.pos = (0, 0, z0)
    O.bodies[bottom].state.vel = (0, 0, 0)


set_specimen_state()
note("%d spheres and 2 walls created" % n)

# the bonds: explicit interactions, made cohesive here, one per specimen bond
brk = [b for b in bonds if b[7]]
clu = [b for b in bonds if not b[7]]
for (i, j, k, c, rest, tensile, compressive, breakable) in bonds:
    I = utils.createInteraction(i, j)
    ph = I.phys
    ph.isCohesive = True
    ph.kn = k
    ph.ks = ks_ratio * k
    ph.FnMax = tensile if breakable else 0.0
    ph.FsMax = 1e30
    ph.tanFrictionAngle = 0.0
    for pid in (i, j):
        O.bodies[pid].state.nbInitBonds += 1
note("%d bond interactions created (%d breakable)" % (len(bonds), len(brk)))

# step 0: initialisation (collider, interaction geometry, JCFpm's reference distances), then back to the specimen
O.step()
set_specimen_state()
bonded = {}
for b in bonds:
    bonded[(min(b[0], b[1]), max(b[0], b[1]))] = b
n_contacts = n_wall = 0
for I in O.interactions:  # real interactions only
    a, b = I.id1, I.id2
    key = (min(a, b), max(a, b))
    if key in bonded:
        if bond_rest == "specimen":
            r1, r2 = parts[a][3], parts[b][3]
            I.phys.initD = r1 + r2 - bonded[key][4]
        continue
    I.phys.initD = 0.0
    if a in (top, bottom) or b in (top, bottom):
        I.phys.kn = kw
        n_wall += 1
    else:
        I.phys.kn = kc
        n_contacts += 1
lost = sum(1 for b in bonds if not O.interactions.has(b[0], b[1]))
if lost:
    sys.exit("yade_jcfpm_ucs: %d bond interactions lost in the initialisation step" % lost)
note("step 0 done: %d contacts and %d platen contacts present at the start" % (n_contacts, n_wall))
t_setup = time.perf_counter() - t_read

for s in range(warmup):
    O.step()
note("warm-up of %d steps done" % warmup)
actions0 = collider.numAction
engine_timing = os.environ.get("YADE_ENGINE_TIMING", "0") == "1"
if engine_timing:
    O.timingEnabled = True
    for e in O.engines:
        e.execTime = 0
per_step = []
pc = time.perf_counter
c0 = time.process_time()
t0 = pc()
for s in range(steps):
    a = pc()
    O.step()
    per_step.append(pc() - a)
t1 = pc()
c1 = time.process_time()
loop = t1 - t0
cpu = c1 - c0
note("timed loop done: %.3f s" % loop)

# physics check at the last step: platen forces (force of each platen on the specimen, z component, N) and bonds
f_top = -O.forces.f(top)[2]
f_bottom = -O.forces.f(bottom)[2]
travel = z1 - O.bodies[top].state.pos[2]


def intact(group):
    cnt = 0
    for b in group:
        if O.interactions.has(b[0], b[1]):
            I = O.interactions[b[0], b[1]]
            if I.isReal and I.phys.isCohesive:
                cnt += 1
    return cnt


intact_brk = intact(brk)
intact_clu = intact(clu)
n_real = sum(1 for I in O.interactions)
n_all = len(O.interactions)
med = statistics.median(per_step)
engines = ""
if engine_timing:
    engines = " " + " ".join("engine_%s_seconds=%.6f" % (type(e).__name__, e.execTime * 1e-9) for e in O.engines)
with open(out_file, "w") as f:
    f.write("code=yade model=JCFpm particles=%d bonds=%d breakable_bonds=%d steps=%d warmup=%d threads=%d time_step=%.6g "
            "loop_seconds=%.6f particle_steps_per_second=%.4g median_step_seconds=%.6g "
            "particle_steps_per_second_median_step=%.4g cpu_seconds=%.3f cpu_share_percent=%.1f "
            "particle_steps_per_cpu_second=%.4g setup_seconds=%.2f verlet_dist=%.6g target_interv=%d "
            "collider_runs_in_loop=%d interactions_real=%d interactions_listed=%d ks_ratio=%.6g bond_rest=%s "
            "damping=%.6g young_sphere=%.6g young_wall=%.6g top_force_z=%.10e bottom_force_z=%.10e "
            "top_platen_travel=%.6g intact_breakable_bonds_at_end=%d intact_cluster_bonds_at_end=%d tension_breaks=%d "
            "shear_breaks=%d%s\n"
            % (n, len(bonds), len(brk), steps, warmup, O.numThreads, dt, loop, n * steps / loop, med, n / med, cpu,
               100 * cpu / loop, n * steps / cpu if cpu > 0 else float("nan"), t_setup, verlet, target_interv,
               collider.numAction - actions0, n_real, n_all, ks_ratio, bond_rest, damping, e_sphere, e_wall,
               f_top, f_bottom, travel, intact_brk, intact_clu, law.nbTensCracks, law.nbShearCracks, engines))
note("result written to %s" % out_file)
