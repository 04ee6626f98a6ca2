# -*- encoding=utf-8 -*-
# bench/yade/clumped_ucs.py — YADE on an exported Arenite specimen (export_specimen.py):
# the same clumped grains, the same bonded sphere pairs, compressed between two platens at
# axial strain rate 1/s; times STEPS steps after 100 untimed ones.
#
#   CLUMPED_NPZ=spec.npz CLUMPED_STEPS=2000 yade -j1 -n -x clumped_ucs.py
#
# Environment (all but CLUMPED_NPZ optional):
#   CLUMPED_NPZ     the exported specimen
#   CLUMPED_STEPS   timed steps (default 2000)
#   CLUMPED_WARMUP  untimed steps before them (default 100)
#   CLUMPED_DT      'arenite' (default: the time step Arenite takes on this specimen),
#                   'pwave' (0.5 x utils.PWaveTimeStep()) or a number in seconds
#   CLUMPED_DISCRETIZATION  grid of appendClumped's union integration (default 20; the
#                   clump masses are then set to Arenite's, the inertia scaled alike)
#
# Model (bench/yade/README.md lists what matches Arenite and what does not):
#   one clump per grain (O.bodies.appendClumped of its member spheres);
#   CohFrictMat, ScGeom6D, Law2_ScGeom6D_CohFrictPhys_CohesionMoment (incremental moments);
#   every bond of the specimen is an interaction made with utils.createInteraction on its
#   sphere pair and set cohesive (normal/shear adhesion = strength x bond area, bending and
#   twisting stiffness of the parallel bond); every other overlapping sphere pair of
#   different grains is made too, force-free at its overlap as built (unp = δ⁰);
#   pair stiffnesses are Arenite's (kn = π min(R)² E/(Ra+Rb), ks = kn/K, plus k̄n A and
#   k̄n A/K for a bond); local damping as Arenite's; two boxes as platens, the bottom one
#   held, the top one moving down at 1/s x the gap.
from __future__ import print_function
import math
import os
import sys
import time

import numpy as np
from yade import utils

env = os.environ.get
npz_path = env('CLUMPED_NPZ') or (sys.argv[1] if len(sys.argv) > 1 else None)
if not npz_path:
	sys.exit('clumped_ucs.py: set CLUMPED_NPZ to a file written by export_specimen.py')
steps = int(env('CLUMPED_STEPS', '2000'))
warmup = int(env('CLUMPED_WARMUP', '100'))
dt_mode = env('CLUMPED_DT', 'arenite')
disc = int(env('CLUMPED_DISCRETIZATION', '20'))
threads = O.numThreads
t_script0 = time.time()

d = dict(np.load(npz_path))  # every array read once (an NpzFile decompresses on each access)
x, r, grain = d['sphere_pos'], d['sphere_radius'], d['sphere_grain']
nsph, ngr = len(r), int(d['grains'])
E, K, mu, rho = float(d['contact_modulus']), float(d['stiffness_ratio']), float(d['friction_coefficient']), float(d['density'])
alpha = float(d['local_damping'])
if float(d['contact_damping_ratio']) != 0.0:
	print('clumped_ucs: note: the specimen has a contact dashpot (contact_damping_ratio = %g); this script has none' % float(d['contact_damping_ratio']))

# ---- materials: the grains' and the platens' (never cohesive, frictionless like Arenite's bench platens)
grainMat = O.materials.append(
        CohFrictMat(
                young=E, poisson=1.0 / K, frictionAngle=math.atan(mu), density=rho, isCohesive=False, momentRotationLaw=False, fragile=True,
                etaRoll=-1., etaTwist=-1., label='grain'
        )
)
# a box-sphere pair (Ig2_Box_Sphere_ScGeom6D: refR1 = refR2 = R) gets kn = 2 Ea E R/(Ea + E) from
# Ip2_CohFrictMat: at most 2 E R (Ea >> E), 0.64 of Arenite's wall stiffness π R E
PLATEN_YOUNG = 1e3 * E
platenMat = O.materials.append(
        CohFrictMat(
                young=PLATEN_YOUNG, poisson=1.0 / K, frictionAngle=0.0, density=rho, isCohesive=False, momentRotationLaw=False,
                label='platen'
        )
)

# ---- grains: one clump per grain (a one-sphere grain is a plain sphere)
members = [[] for _ in range(ngr)]
for s in range(nsph):
	members[int(grain[s])].append(s)
body_of_sphere = np.empty(nsph, dtype=np.int64)
mass_ratio = []
for g in range(ngr):
	ms = members[g]
	bodies = [utils.sphere(tuple(float(c) for c in x[s]), float(r[s]), material=grainMat) for s in ms]
	if len(ms) == 1:
		bid = O.bodies.append(bodies[0])
		body_of_sphere[ms[0]] = bid
		b = O.bodies[bid]
	else:
		cid, mids = O.bodies.appendClumped(bodies, discretization=disc)
		for s, m in zip(ms, mids):
			body_of_sphere[s] = m
		b = O.bodies[cid]
	f = float(d['grain_mass'][g]) / b.state.mass
	mass_ratio.append(f)
	b.state.mass = float(d['grain_mass'][g])
	b.state.inertia = b.state.inertia * f
mass_ratio = np.array(mass_ratio)

# ---- platens: boxes whose inner faces are Arenite's platen planes
zb, zt = float(d['platen_z_bottom']), float(d['platen_z_top'])
cx, cy = (float(c) for c in d['centre_xy'])
half = 1.5 * float(d['radius_xy'])
th = 2.0 * float(r.max())
bot = O.bodies.append(utils.box((cx, cy, zb - th), (half, half, th), fixed=True, material=platenMat))
top = O.bodies.append(utils.box((cx, cy, zt + th), (half, half, th), fixed=True, material=platenMat))

O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], label='collider'),
        InteractionLoop(
                [Ig2_Sphere_Sphere_ScGeom6D(), Ig2_Box_Sphere_ScGeom6D()],
                [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=False, setCohesionOnNewContacts=False)],
                [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True, always_use_moment_law=False, label='law')],
        ),
        NewtonIntegrator(damping=alpha, label='newton'),
]

# ---- the listed pairs: every overlapping pair of different grains, then every bond
pwave = utils.PWaveTimeStep()
if dt_mode == 'arenite':
	O.dt = float(d['arenite_dt'])
elif dt_mode == 'pwave':
	O.dt = 0.5 * pwave
else:
	O.dt = float(dt_mode)
tanphi = math.tan(math.atan(mu))
bond_key = set()
ba, bb = d['bond_a'], d['bond_b']
for k in range(len(ba)):
	a, b = int(ba[k]), int(bb[k])
	bond_key.add((min(a, b), max(a, b)))


def make_pair(a, b):
	i = utils.createInteraction(int(body_of_sphere[a]), int(body_of_sphere[b]))
	p = i.phys
	p.unp = i.geom.penetrationDepth  # force-free as built: the reference overlap δ⁰ (or gap)
	p.maxRollPl = -1.
	p.maxTwistPl = -1.
	p.tangensOfFrictionAngle = tanphi
	return i


n_contact_pairs = 0
oa, ob, okn = d['overlap_a'], d['overlap_b'], d['overlap_kn']
contact_kn = {}
for k in range(len(oa)):
	a, b = int(oa[k]), int(ob[k])
	contact_kn[(a, b)] = float(okn[k])
	if (a, b) in bond_key:
		continue
	i = make_pair(a, b)
	p = i.phys
	p.kn = float(okn[k])
	p.ks = p.kn / K
	p.cohesionBroken = True
	p.normalAdhesion = 0.
	p.shearAdhesion = 0.
	p.fragile = False  # in tension: unp follows the overlap; erased once the spheres part (unpMax = 0)
	p.unpMax = 0.
	p.momentRotationLaw = False
	n_contact_pairs += 1

bkn, bkr, bktw = d['bond_kn'], d['bond_kr'], d['bond_ktw']
brad, bsn, bss = d['bond_radius'], d['bond_normal_strength'], d['bond_shear_strength']
for k in range(len(ba)):
	a, b = int(ba[k]), int(bb[k])
	i = make_pair(a, b)
	p = i.phys
	kn = float(bkn[k]) + contact_kn.get((min(a, b), max(a, b)), 0.0)  # bond + contact (compression)
	p.kn = kn
	p.ks = kn / K
	p.kr = float(bkr[k])
	p.ktw = float(bktw[k])
	A = math.pi * float(brad[k])**2
	p.normalAdhesion = float(bsn[k]) * A
	p.shearAdhesion = float(bss[k]) * A
	p.cohesionBroken = False
	p.fragile = True
	p.momentRotationLaw = True


def cohesive_count():
	return sum(1 for i in O.interactions if i.isReal and isinstance(i.phys, CohFrictPhys) and not i.phys.cohesionBroken)


# the overlap as built of every listed pair (0 for a bond across a gap), by YADE body ids
delta0 = {}
for k in range(len(oa)):
	a, b = int(body_of_sphere[int(oa[k])]), int(body_of_sphere[int(ob[k])])
	delta0[(min(a, b), max(a, b))] = float(d['overlap_depth'][k])


def contact_counts():
	"""sphere-sphere pairs: geometrically overlapping; carrying a compressive force (YADE's δ > unp);
	and overlapping more than as built (δ > δ⁰, Arenite's contacts with fn > 0)"""
	geo = force = arenite_like = 0
	for i in O.interactions:
		if not i.isReal or i.id1 in (bot, top) or i.id2 in (bot, top):
			continue
		un = i.geom.penetrationDepth
		if un > 0:
			geo += 1
		if un - i.phys.unp > 0:
			force += 1
		if un > 0 and un > delta0.get((min(i.id1, i.id2), max(i.id1, i.id2)), 0.0):
			arenite_like += 1
	return geo, force, arenite_like


bonds0 = cohesive_count()
# check the platen stiffness against Arenite's π R E on the first platen contact
O.bodies[top].state.vel = Vector3(0, 0, -float(d['platen_speed']))
O.run(1, True)
wall_check = ''
for i in O.interactions:
	if i.isReal and (i.id1 in (bot, top) or i.id2 in (bot, top)):
		sid = i.id2 if i.id1 in (bot, top) else i.id1
		R = O.bodies[sid].shape.radius
		wall_check = 'platen kn / (pi R E) = %.4f (radius1 %.4g, radius2 %.4g, R %.4g)' % (i.phys.kn / (math.pi * R * E), i.geom.refR1, i.geom.refR2, R)
		break
O.run(max(0, warmup - 1), True)
geo0, force0, al0 = contact_counts()
t_setup = time.time() - t_script0
print(
        'CLUMPED setup: grains=%d spheres=%d bonds (cohesive pairs) %d of %d listed, force-free overlapping pairs %d, '
        'dt=%.4e s (arenite %.4e, 0.5*PWaveTimeStep %.4e), damping=%.2f, clump mass / union mass (appendClumped, '
        'discretization %d) %.4f..%.4f, %s, setup %.1f s' % (
                ngr, nsph, bonds0, len(ba), n_contact_pairs, O.dt, float(d['arenite_dt']), 0.5 * pwave, alpha, disc, (1. / mass_ratio).min(),
                (1. / mass_ratio).max(), wall_check or 'no platen contact yet', t_setup
        )
)
print('CLUMPED before timing (after %d steps): overlapping sphere pairs %d, force-carrying (δ > unp) %d, δ > δ⁰ as built %d, interactions %d' %
      (warmup, geo0, force0, al0, len([i for i in O.interactions if i.isReal])))
sys.stdout.flush()

t0, c0 = time.time(), time.process_time()
O.run(steps, True)
wall, cpu = time.time() - t0, time.process_time() - c0
geo1, force1, al1 = contact_counts()
fz = O.forces.f(top, sync=True)[2]
vmax = max(O.bodies[i].state.vel.norm() for i in range(len(O.bodies)) if O.bodies[i].isClump or O.bodies[i].isStandalone)
print('CLUMPED timed: steps=%d wall=%.3f s cpu=%.3f s, bonds intact %d, overlapping pairs %d, force-carrying (δ > unp) %d, δ > δ⁰ as built %d, '
      'top platen force %.4g N, max grain speed %.3g m/s (platen %.3g m/s), ns per grain-step %.1f' %
      (steps, wall, cpu, cohesive_count(), geo1, force1, al1, fz, vmax, float(d['platen_speed']), 1e9 * wall / (ngr * steps)))
print('yade particle_steps_per_s=%.6g spheres_per_s=%.6g grains=%d spheres=%d steps=%d threads=%d' %
      (ngr * steps / wall, nsph * steps / wall, ngr, nsph, steps, threads))
sys.stdout.flush()
