"""Bonded uniaxial compression in ESyS-Particle on bdem's specimen (docs/performance.md, "Bonded specimen").

Run by run_esys.sh (one worker process, OpenMPI):
    mpirun --allow-run-as-root -np 1 esysparticle esys_ucs.py
with the environment
    ESYS_SPECIMEN  bdem bonded specimen file (bench_kernels with BDEM_BENCH_SPECIMEN_OUT, specimen_io.py)
    ESYS_STEPS     timed steps (default 2000)
    ESYS_WARMUP    untimed steps before them (default 200)
    ESYS_OUT       result file (key=value lines), default esys_result.txt in the working directory

The model (the ESyS-Particle model closest to bdem's bonds): non-rotational spheres
(NRotSphere) with bdem's positions, radii and masses; every intact bdem bond becomes an
NRotShortBond (central linear spring whose rest length is the distance at bond creation, the
same stress-free rest length bdem's shipped specimens use; breaks in tension only, at an
extension of breakDistance x rest length); breakable bonds (tag 1) get bdem's mean breakable
stiffness and the mean extension at bdem's tensile strength, cluster bonds (tag 2) bdem's
mean cluster stiffness and never break. Unbonded pairs: NRotElastic with bdem's contact
stiffness, excluded while a bond lives; platens: NRotElasticWall with bdem's platen stiffness (normalK = k / (pi r_mean): ESyS scales wall stiffness by pi r).
The top platen moves at bdem's platen velocity (a Python Runnable calling moveWallBy every
step, as in the ESyS-Particle tutorial). Differences to bdem, none of them extra work for
ESyS: no dashpots (bdem: bonds, contacts and platens are damped), no compressive bond failure,
no progressive (Eq. 2-3) strength reduction, one stiffness per bond group.
"""
import math
import os
import sys
import time

here = os.path.dirname(os.path.abspath(sys.argv[0])) if sys.argv and sys.argv[0] else os.getcwd()
sys.path.insert(0, os.environ.get("ESYS_PEERS_DIR", here))
from specimen_io import read_specimen  # noqa: E402

from esys.lsm import (LsmMpi, NRotSphere, NRotShortBondPrms, NRotElasticPrms,  # noqa: E402
                      NRotElasticWallPrms, Runnable, WallVectorFieldSaverPrms,
                      InteractionScalarFieldSaverPrms)
from esys.lsm.util import Vec3, BoundingBox  # noqa: E402
from esys.lsm.geometry import TaggedIdConnection  # noqa: E402

spec_file = os.environ["ESYS_SPECIMEN"]
steps = int(os.environ.get("ESYS_STEPS", "2000"))
warmup = int(os.environ.get("ESYS_WARMUP", "200"))
out_file = os.environ.get("ESYS_OUT", "esys_result.txt")
out_dir = os.path.dirname(os.path.abspath(out_file))
verlet = os.environ.get("ESYS_VERLET_DIST")

t_read = time.perf_counter()


def note(msg):
    sys.stderr.write("esys_ucs: %.2f s: %s\n" % (time.perf_counter() - t_read, msg))
    sys.stderr.flush()

sp = read_specimen(spec_file)
parts, bonds = sp["particles"], sp["bonds"]
n = len(parts)
dt = sp["time_step"]
rho = sp["density"]
rmax = max(p[3] for p in parts)
skin = float(verlet) if verlet else sp["skin"]

sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.0 * rmax + skin, verletDist=skin)
sim.setNumTimeSteps(warmup + steps)
if os.environ.get("ESYS_TIMING", "1") != "0":
    # ESyS's own per-step timings, one CSV row per step: esys_timing_worker0.csv (rank 0, the
    # master: RunOneStep = its whole step) and esys_timing_worker1.csv (the worker's phases)
    sim.setSlaveTimingFileName(os.path.join(out_dir, "esys_timing_worker"))
sim.setTimeStepSize(dt)
lo = [min(p[d] - p[3] for p in parts) for d in range(3)]
hi = [max(p[d] + p[3] for p in parts) for d in range(3)]
z0, z1 = sp["platen_bottom_z"], sp["platen_top_z"]
m = 4 * rmax
sim.setSpatialDomain(BoundingBox(Vec3(lo[0] - m, lo[1] - m, min(lo[2], z0) - m),
                                 Vec3(hi[0] + m, hi[1] + m, max(hi[2], z1) + m)))
for pid, (x, y, z, r, vx, vy, vz) in enumerate(parts):
    sim.createParticle(NRotSphere(id=pid, posn=Vec3(x, y, z), radius=r, mass=rho * 4.0 / 3.0 * math.pi * r ** 3))
note("particles created")
for pid, (x, y, z, r, vx, vy, vz) in enumerate(parts):
    if vx or vy or vz:
        sim.setParticleVelocity(pid, Vec3(vx, vy, vz))

note("velocities set")
# bond groups: breakable (tag 1) and cluster (tag 2) bonds, mean stiffness of each
brk = [b for b in bonds if b[7]]
clu = [b for b in bonds if not b[7]]
k_brk = sum(b[2] for b in brk) / max(1, len(brk))
k_clu = sum(b[2] for b in clu) / max(1, len(clu))
# extension at the tensile strength, relative to the rest length (mean over breakable bonds)
rel_break = sum(b[5] / b[2] / b[4] for b in brk) / max(1, len(brk))
sim.createConnections([TaggedIdConnection(b[0], b[1], 1 if b[7] else 2) for b in bonds])
note("connections created")
groups = []
if brk:
    sim.createInteractionGroup(NRotShortBondPrms(name="bonds", normalK=k_brk, breakDistance=rel_break, tag=1))
    groups.append("bonds")
if clu:
    sim.createInteractionGroup(NRotShortBondPrms(name="cluster_bonds", normalK=k_clu, breakDistance=1e3, tag=2))
    groups.append("cluster_bonds")
sim.createInteractionGroup(NRotElasticPrms(name="repel", normalK=sp["contact_stiffness"], scaling=False))
for g in groups:
    sim.createExclusion(interactionName1=g, interactionName2="repel")
# ESyS scales a 3-D elastic wall's normalK by pi r (Model/EWallInteraction.hpp: m_k = pi r k): one
# value per wall cannot give every particle bdem's platen stiffness, so the mean radius is used
rmean = sum(p[3] for p in parts) / n
k_wall = sp["platen_stiffness"] / (math.pi * rmean)
sim.createWall(name="bottom", posn=Vec3(0, 0, z0), normal=Vec3(0, 0, 1))
sim.createWall(name="top", posn=Vec3(0, 0, z1), normal=Vec3(0, 0, -1))
sim.createInteractionGroup(NRotElasticWallPrms(name="bottom_repel", wallName="bottom", normalK=k_wall))
sim.createInteractionGroup(NRotElasticWallPrms(name="top_repel", wallName="top", normalK=k_wall))


def esys_cpu_seconds():
    """CPU seconds (user + system) of this process and of its sibling processes (the MPI worker
    started by the same mpirun), from /proc; {pid: seconds}."""
    tick = os.sysconf("SC_CLK_TCK")
    parent = os.getppid()
    out = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % d) as f:
                st = f.read()
        except OSError:
            continue
        w = st[st.rindex(")") + 2:].split()
        if int(d) == os.getpid() or int(w[1]) == parent:
            out[int(d)] = (int(w[11]) + int(w[12])) / tick
    return out

# physics check, saved once, at the last step: platen forces and intact breakable bonds
last = warmup + steps - 1
wall_file = os.path.join(out_dir, "esys_wall_force.dat")
bond_file = os.path.join(out_dir, "esys_bond_count.dat")
check = os.environ.get("ESYS_CHECK", "1") != "0"  # ESYS_CHECK=0: no field savers
if check:
    sim.createFieldSaver(WallVectorFieldSaverPrms(wallName=["top", "bottom"], fieldName="Force", fileName=wall_file,
                                                  fileFormat="RAW_SERIES", beginTimeStep=last, endTimeStep=last,
                                                  timeStepIncr=1))
if brk and check:
    sim.createFieldSaver(InteractionScalarFieldSaverPrms(interactionName="bonds", fieldName="count", fileName=bond_file,
                                                         fileFormat="SUM", beginTimeStep=last, endTimeStep=last,
                                                         timeStepIncr=1))


class Loader(Runnable):
    """Moves the top platen down at the platen velocity and times the steps after the warm-up."""

    def __init__(self):
        Runnable.__init__(self)
        self.step = 0
        self.dz = -sp["platen_velocity"] * dt
        self.t0 = self.t1 = None

    def run(self):
        if self.step == warmup:
            self.t0 = time.perf_counter()
            self.c0 = time.process_time()
            self.p0 = esys_cpu_seconds()
        sim.moveWallBy("top", Vec3(0, 0, self.dz))
        self.step += 1


class Stopwatch(Runnable):
    def __init__(self, loader):
        Runnable.__init__(self)
        self.loader = loader
        self.k = 0

    def run(self):
        self.k += 1
        if self.k == warmup + steps:
            self.loader.t1 = time.perf_counter()
            self.loader.c1 = time.process_time()
            self.loader.p1 = esys_cpu_seconds()


loader = Loader()
watch = Stopwatch(loader)
sim.addPreTimeStepRunnable(loader)
sim.addPostTimeStepRunnable(watch)
t_setup = time.perf_counter() - t_read
note("set up")
sim.run()
note("run done")
loop = loader.t1 - loader.t0
me = os.getpid()
workers = [p for p in loader.p1 if p != me and p in loader.p0]
worker_cpu = sum(loader.p1[p] - loader.p0[p] for p in workers)
with open(out_file, "w") as f:
    f.write("code=esys-particle model=NRotShortBond particles=%d bonds=%d breakable_bonds=%d steps=%d warmup=%d "
            "time_step=%.6g loop_seconds=%.6f particle_steps_per_second=%.4g master_cpu_seconds=%.3f "
            "worker_cpu_seconds=%.3f workers=%d worker_cpu_share_percent=%.1f particle_steps_per_worker_cpu_second=%.4g "
            "setup_seconds=%.2f verlet_dist=%.6g grid_spacing=%.6g k_bond=%.6g k_cluster=%.6g rel_break=%.6g "
            "\n"
            % (n, len(bonds), len(brk), steps, warmup, dt, loop, n * steps / loop, loader.c1 - loader.c0,
               worker_cpu, len(workers), 100 * worker_cpu / loop, n * steps / worker_cpu if worker_cpu > 0 else float("nan"), t_setup,
               skin, 2.0 * rmax + skin, k_brk, k_clu, rel_break))
note("result written to %s" % out_file)
sim.exit()
