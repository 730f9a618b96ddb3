#!/usr/bin/env python3
"""Generates tvsim's own meshes (Wavefront OBJ with MTL materials) into assets/meshes/.

Standard library only. Units: metres; z up; each mesh's frame is documented below and in
assets/README.md. Run:  python3 assets/make_assets.py
"""
import math
import os

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "meshes")

MATERIALS = {
    "foil": (0.83, 0.66, 0.22),      # multilayer insulation, gold
    "white": (0.88, 0.88, 0.86),
    "tank": (0.72, 0.74, 0.78),      # titanium tank
    "panel": (0.10, 0.16, 0.42),     # solar cells
    "frame": (0.55, 0.56, 0.58),
    "nozzle": (0.30, 0.30, 0.32),
    "dark": (0.18, 0.18, 0.20),
    "arm": (0.90, 0.45, 0.12),       # arm links
    "joint": (0.25, 0.27, 0.30),
    "cup": (0.20, 0.55, 0.75),
}


class Mesh:
    def __init__(self):
        self.v, self.n, self.groups = [], [], []  # groups: (material, [faces of (vi, ni) triples])

    def part(self, material):
        self.groups.append((material, []))
        return self.groups[-1][1]

    def add(self, faces, pts, nrm, tris):
        b = len(self.v)
        self.v += pts
        self.n += nrm
        for t in tris:
            faces.append(tuple(b + i for i in t))

    def triangles(self):
        return sum(len(f) for _, f in self.groups)


def norm(a):
    l = math.sqrt(sum(x * x for x in a)) or 1.0
    return tuple(x / l for x in a)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def basis(axis):
    """Two unit vectors perpendicular to axis (right-handed with it)."""
    a = norm(axis)
    t = (1.0, 0.0, 0.0) if abs(a[0]) < 0.9 else (0.0, 1.0, 0.0)
    u = norm(cross(a, t))
    return u, cross(a, u), a


def box(m, mat, c, e):
    f = m.part(mat)
    h = [x / 2 for x in e]
    for ax in range(3):
        for s in (-1, 1):
            n = [0.0, 0.0, 0.0]
            n[ax] = float(s)
            u, v = [0.0] * 3, [0.0] * 3
            u[(ax + 1) % 3] = h[(ax + 1) % 3]
            v[(ax + 2) % 3] = h[(ax + 2) % 3]
            if s < 0:
                u, v = v, u
            ctr = [c[i] + n[i] * h[i] for i in range(3)]
            pts = [tuple(ctr[i] + a * u[i] + b * v[i] for i in range(3)) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            m.add(f, pts, [tuple(n)] * 4, [(0, 1, 2), (0, 2, 3)])


def revolve(m, mat, c, axis, profile, seg=24, caps=True):
    """Surface of revolution: profile = [(r, z, nr, nz)], z along axis from c."""
    f = m.part(mat)
    u, v, a = basis(axis)
    pts, nrm = [], []
    for r, z, nr, nz in profile:
        for i in range(seg + 1):
            t = 2 * math.pi * i / seg
            d = tuple(math.cos(t) * u[k] + math.sin(t) * v[k] for k in range(3))
            pts.append(tuple(c[k] + r * d[k] + z * a[k] for k in range(3)))
            nrm.append(norm(tuple(nr * d[k] + nz * a[k] for k in range(3))))
    tris = []
    row = seg + 1
    for j in range(len(profile) - 1):
        for i in range(seg):
            p, q = j * row + i, (j + 1) * row + i
            if profile[j][0] > 1e-9:
                tris.append((p, p + 1, q + 1))
            if profile[j + 1][0] > 1e-9:
                tris.append((p, q + 1, q))
    m.add(f, pts, nrm, tris)
    if caps:
        for (r, z, _, _), s in ((profile[0], -1), (profile[-1], 1)):
            if r <= 1e-9:
                continue
            ctr = tuple(c[k] + z * a[k] for k in range(3))
            ring = [tuple(ctr[k] + r * (math.cos(2 * math.pi * i / seg) * u[k] + math.sin(2 * math.pi * i / seg) * v[k]) for k in range(3)) for i in range(seg)]
            n = tuple(s * x for x in a)
            tr = [(0, 1 + i, 1 + (i + 1) % seg) if s > 0 else (0, 1 + (i + 1) % seg, 1 + i) for i in range(seg)]
            m.add(f, [ctr] + ring, [n] * (seg + 1), tr)


def cylinder(m, mat, c, axis, r, length, seg=24):
    revolve(m, mat, c, axis, [(r, -length / 2, 1, 0), (r, length / 2, 1, 0)], seg)


def sphere(m, mat, c, r, seg=24, axis=(0, 0, 1)):
    rings = seg // 2
    prof = []
    for j in range(rings + 1):
        th = math.pi * j / rings
        prof.append((r * math.sin(th) if 0 < j < rings else 0.0, -r * math.cos(th), math.sin(th), -math.cos(th)))
    revolve(m, mat, c, axis, prof, seg, caps=False)


def capsule(m, mat, c, axis, r, length, seg=24):
    q = seg // 4
    prof = []
    for j in range(q + 1):
        th = 0.5 * math.pi * j / q
        prof.append((r * math.sin(th) if j else 0.0, -length / 2 - r * math.cos(th), math.sin(th), -math.cos(th)))
    for j in range(q + 1):
        th = 0.5 * math.pi * j / q
        prof.append((r * math.cos(th) if j < q else 0.0, length / 2 + r * math.sin(th), math.cos(th), math.sin(th)))
    revolve(m, mat, c, axis, prof, seg, caps=False)


def nozzle(m, mat, c, axis, r_throat, r_exit, length, seg=16):
    """Bell nozzle opening along axis from c (thrust acts against axis)."""
    s = math.hypot(r_exit - r_throat, length)
    nr, nz = length / s, -(r_exit - r_throat) / s
    revolve(m, mat, c, axis, [(r_throat, 0.0, nr, nz), (r_exit, length, nr, nz)], seg, caps=False)
    # inner wall, so the bell is visible from its open end
    revolve(m, "dark", c, axis, [(r_exit * 0.97, length, -nr, -nz), (r_throat * 0.9, 0.0, -nr, -nz)], seg, caps=False)


def write(m, name, comment):
    os.makedirs(OUT, exist_ok=True)
    mtl = name + ".mtl"
    used = sorted({g for g, _ in m.groups})
    with open(os.path.join(OUT, mtl), "w") as f:
        f.write("# tvsim asset materials (project's own, see assets/LICENSE)\n")
        for g in used:
            r, gg, b = MATERIALS[g]
            f.write(f"newmtl {g}\nKa 0 0 0\nKd {r:.3f} {gg:.3f} {b:.3f}\nKs 0.2 0.2 0.2\nNs 32\nd 1\n\n")
    with open(os.path.join(OUT, name + ".obj"), "w") as f:
        f.write(f"# tvsim asset '{name}' generated by assets/make_assets.py (project's own, see assets/LICENSE)\n")
        for line in comment.strip().splitlines():
            f.write(f"# {line}\n")
        f.write(f"# {len(m.v)} vertices, {m.triangles()} triangles\nmtllib {mtl}\n")
        for p in m.v:
            f.write("v %.5f %.5f %.5f\n" % p)
        for n in m.n:
            f.write("vn %.4f %.4f %.4f\n" % n)
        for g, faces in m.groups:
            f.write(f"usemtl {g}\n")
            for a, b, c in faces:
                f.write(f"f {a+1}//{a+1} {b+1}//{b+1} {c+1}//{c+1}\n")
    print(f"{name}.obj: {len(m.v)} vertices, {m.triangles()} triangles")


# ---------------------------------------------------------------- spacecraft
BUS = (1.2, 1.2, 1.6)  # [m] full extents, frame at the bus centre


def bus_parts(m, with_tanks):
    box(m, "foil", (0, 0, 0), BUS)
    # top deck, slightly proud of the foil
    box(m, "white", (0, 0, BUS[2] / 2 + 0.01), (BUS[0] * 0.96, BUS[1] * 0.96, 0.02))
    # antenna: mast and dish on the top deck
    cylinder(m, "frame", (0, 0, BUS[2] / 2 + 0.17), (0, 0, 1), 0.03, 0.30, 12)
    revolve(m, "white", (0, 0, BUS[2] / 2 + 0.32), (0, 0, 1),
            [(0.02, 0.0, 0.48, -0.88), (0.35, 0.18, 0.48, -0.88)], 32, caps=False)
    revolve(m, "white", (0, 0, BUS[2] / 2 + 0.32), (0, 0, 1),
            [(0.35, 0.18, -0.48, 0.88), (0.02, 0.0, -0.48, 0.88)], 32, caps=False)
    # four thrusters at the bottom corners, pointing down and slightly out
    for sx in (-1, 1):
        for sy in (-1, 1):
            c = (sx * 0.45, sy * 0.45, -BUS[2] / 2)
            nozzle(m, "nozzle", c, (0.15 * sx, 0.15 * sy, -1), 0.03, 0.08, 0.16)
    # main engine
    nozzle(m, "nozzle", (0, 0, -BUS[2] / 2), (0, 0, -1), 0.06, 0.16, 0.30, 24)
    # solar panel wings on +-y: boom, yoke and a 3-panel array with a frame
    for s in (-1, 1):
        cylinder(m, "frame", (0, s * (BUS[1] / 2 + 0.25), 0.1), (0, 1, 0), 0.025, 0.5, 12)
        for k in range(3):
            y0 = s * (BUS[1] / 2 + 0.5 + 0.02 + k * 0.92 + 0.45)
            box(m, "frame", (0, y0, 0.1), (1.04, 0.92, 0.03))
            box(m, "panel", (0, y0, 0.1), (0.96, 0.84, 0.04))
    if with_tanks:
        for s in (-1, 1):
            tank(m, (s * (BUS[0] / 2 + 0.05), 0.0, -0.1))


def tank(m, c=(0.0, 0.0, 0.0)):
    """Propellant tank: capsule radius 0.28 m, cylinder 0.5 m, axis z, centred on c."""
    capsule(m, "tank", c, (0, 0, 1), 0.28, 0.5, 32)
    cylinder(m, "frame", c, (0, 0, 1), 0.285, 0.04, 32)  # girth ring


m = Mesh()
bus_parts(m, with_tanks=True)
write(m, "spacecraft", """Spacecraft: bus 1.2 x 1.2 x 1.6 m (frame at its centre, z along the long axis), two
propellant tanks half outside the -x and +x faces at (+-0.65, 0, -0.1) m, four
attitude thrusters and a main engine on the -z face, antenna on +z, solar wings along +-y
(tip at +-3.9 m).""")
m = Mesh()
bus_parts(m, with_tanks=False)
write(m, "spacecraft_bus", "The spacecraft without its tanks (place tank.obj where a scene puts its tanks).")
m = Mesh()
tank(m)
write(m, "tank", "Propellant tank: capsule of radius 0.28 m with a 0.5 m cylinder along z, centred at the origin.")
m = Mesh()
nozzle(m, "nozzle", (0, 0, 0), (0, 0, -1), 0.03, 0.08, 0.16)
write(m, "thruster", "Thruster bell: throat at the origin, opening along -z (0.16 m long, exit radius 0.08 m).")

# ---------------------------------------------------------------- arm
m = Mesh()
capsule(m, "arm", (0.5, 0, 0), (1, 0, 0), 0.05, 0.9, 24)
cylinder(m, "joint", (0, 0, 0), (0, 0, 1), 0.08, 0.14, 24)
cylinder(m, "joint", (1, 0, 0), (0, 0, 1), 0.065, 0.12, 24)
write(m, "arm_link", """Arm link of length 1 m along +x: joint housing (axis z) at the origin, the next joint
at x = 1 m. Scale x by the link length (keep y and z at the radius scale you want).""")
m = Mesh()
cylinder(m, "joint", (0, 0, 0.1), (0, 0, 1), 0.18, 0.2, 32)
cylinder(m, "dark", (0, 0, 0.25), (0, 0, 1), 0.1, 0.1, 24)
box(m, "frame", (0, 0, 0.01), (0.5, 0.5, 0.02))
write(m, "arm_base", "Arm base: pedestal on z = 0 up to z = 0.3 m, first joint axis along z through the origin.")
m = Mesh()
# cup: open cylinder, wall 4 mm, bottom 5 mm, outer radius 0.04 m, height 0.10 m, base on z = 0
R, H, T = 0.04, 0.10, 0.004
revolve(m, "cup", (0, 0, 0), (0, 0, 1), [(0.0, 0.0, 0, -1), (R, 0.0, 0, -1)], 40, caps=False)
revolve(m, "cup", (0, 0, 0), (0, 0, 1), [(R, 0.0, 1, 0), (R, H, 1, 0)], 40, caps=False)
revolve(m, "cup", (0, 0, 0), (0, 0, 1), [(R, H, 0, 1), (R - T, H, 0, 1)], 40, caps=False)
revolve(m, "cup", (0, 0, 0), (0, 0, 1), [(R - T, H, -1, 0), (R - T, 0.005, -1, 0)], 40, caps=False)
revolve(m, "cup", (0, 0, 0), (0, 0, 1), [(R - T, 0.005, 0, 1), (0.0, 0.005, 0, 1)], 40, caps=False)
write(m, "cup", "Container (cup): outer radius 0.04 m, height 0.10 m, wall 4 mm, bottom 5 mm, base on z = 0, open at the top.")
