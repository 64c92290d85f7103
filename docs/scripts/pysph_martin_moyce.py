"""The Martin & Moyce (1952) n^2 = 2 dam break of `cases/martin_moyce_dambreak` in PySPH 1.0b2,
for a side-by-side run against the peer named in issue #6 (not part of the test suite).

Scene: tank 0.8 x 0.2 x 0.5 m (free top), column 0.2 x 0.2 x 0.4 m at x = 0, particle spacing
d (default 10 mm: 20 x 20 x 40 = 16 000 fluid particles, as ours), three layers of boundary
particles outside every wall, fixed dt = 5e-4 s to t = 0.36 s (720 steps), nu = 1e-6 m^2/s,
g = 9.8 m/s^2, quintic spline kernel with h = 1.3 d (PySPH's dam_break_2d settings for IISPH and
SISPH).

Setup (outside the repository):
    python3 -m venv /tmp/pysph/venv && /tmp/pysph/venv/bin/pip install pysph==1.0b2
Run (2 OpenMP threads, as the issue's numbers):
    OMP_NUM_THREADS=2 /tmp/pysph/venv/bin/python docs/scripts/pysph_martin_moyce.py \
        --openmp --scheme iisph --pfreq 10 -d /tmp/pysph/mm_iisph
    /tmp/pysph/venv/bin/python docs/scripts/pysph_martin_moyce.py --front /tmp/pysph/mm_iisph
The second call prints the front error with the measure of the ISPH issue (docs/isph.md
section 9): the front is the largest x of the main body (the largest set of particles connected
through face/edge/corner-adjacent cells of edge d) plus d/2, Z = x_f/a against
T = t sqrt(2g/a); the largest relative error over 0.8 <= T <= 2.5 against table 2, minimised
over a lead 0 <= Delta T <= MM_MAX_LEAD (step 0.001; default 0.2, the bound of the comparison in
docs/benchmarks.md; MM_MAX_LEAD=0.3 applies the criterion of docs/isph.md section 9), the
experiment linearly interpolated.
"""

import os
import sys

import numpy as np

A = 0.2
G = 9.8
TANK = (0.8, 0.2, 0.5)
COLUMN = (0.2, 0.2, 0.4)
RHO0 = 1000.0
NU = 1e-6
DT = 5e-4
TF = 0.36
HDX = float(os.environ.get('MM_HDX', '1.3'))
LAYERS = int(os.environ.get('MM_LAYERS', '3'))
MAX_LEAD = float(os.environ.get('MM_MAX_LEAD', '0.2'))
TABLE2 = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..',
                      'shared', 'data', 'martin_moyce_1952_surge_front_n2_table2.csv')


def main_body_front(x, y, z, d):
    """Largest x of the main body plus d/2 (fluid-proc `surge_front_x_m`)."""
    cells = {}
    for k, key in enumerate(zip(np.floor(x / d).astype(int), np.floor(y / d).astype(int),
                                np.floor(z / d).astype(int))):
        cells.setdefault(key, []).append(k)
    seen = set()
    best, best_x = 0, -np.inf
    for start in cells:
        if start in seen:
            continue
        seen.add(start)
        stack, members = [start], []
        while stack:
            c = stack.pop()
            members.extend(cells[c])
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    for dz in (-1, 0, 1):
                        nc = (c[0] + dx, c[1] + dy, c[2] + dz)
                        if nc in cells and nc not in seen:
                            seen.add(nc)
                            stack.append(nc)
        if len(members) > best:
            best, best_x = len(members), x[members].max()
    return best_x + 0.5 * d


def front_error(times, fronts):
    """Lead-minimised largest relative error over 0.8 <= T <= 2.5 (lead <= MAX_LEAD)."""
    rows = [line.split(',') for line in open(TABLE2)
            if line.strip() and not line.startswith('#')]
    exp = np.array([[float(v) for v in row] for row in rows[1:]])  # rows[0]: column names
    te, ze = exp[:, 0], exp[:, 1]
    scale = np.sqrt(2.0 * G / A)
    T = np.asarray(times) * scale
    Z = np.asarray(fronts) / A
    sel = (T >= 0.8) & (T <= 2.5)
    best = (np.inf, 0.0)
    for lead in np.arange(0.0, MAX_LEAD + 1e-12, 0.001):
        tt = T[sel] + lead
        ok = tt <= te.max()
        err = np.max(np.abs(Z[sel][ok] - np.interp(tt[ok], te, ze)) / np.interp(tt[ok], te, ze))
        if err < best[0]:
            best = (err, lead)
    return best


def report(out_dir):
    from pysph.solver.utils import iter_output, get_files
    files = get_files(out_dir)
    d = None
    times, fronts = [], []
    for sd, fluid in iter_output(files, 'fluid'):
        if d is None:
            d = fluid.m[0] / RHO0
            d = d ** (1.0 / 3.0)
        times.append(sd['t'])
        fronts.append(main_body_front(fluid.x, fluid.y, fluid.z, d))
    err, lead = front_error(times, fronts)
    print('d = %.4g m, %d outputs to t = %.4f s: front error %.2f %% (lead %.3f)'
          % (d, len(times), times[-1], 100 * err, lead))
    for t, f in zip(times, fronts):
        if abs((t / 0.05) - round(t / 0.05)) < 1e-6:
            print('  t = %.3f s  T = %.3f  Z = %.3f' % (t, t * np.sqrt(2 * G / A), f / A))


def run():
    from pysph.base import kernels
    KERNEL = getattr(kernels, os.environ.get('MM_KERNEL', 'QuinticSpline'))
    from pysph.base.utils import get_particle_array
    from pysph.solver.application import Application
    from pysph.sph.iisph import IISPHScheme
    from pysph.sph.isph.sisph import SISPHScheme
    from pysph.sph.scheme import SchemeChooser

    class MartinMoyce3D(Application):
        def add_user_options(self, group):
            group.add_argument('--spacing', action='store', type=float, dest='spacing',
                               default=0.01, help='Particle spacing d, m.')

        def consume_user_options(self):
            self.d = self.options.spacing

        def create_scheme(self):
            iisph = IISPHScheme(fluids=['fluid'], solids=['boundary'], dim=3, nu=NU,
                                rho0=RHO0, gz=-G)
            c0 = 10.0 * np.sqrt(2.0 * G * COLUMN[2])
            sisph = SISPHScheme(fluids=['fluid'], solids=['boundary'], dim=3, nu=NU, c0=c0,
                                rho0=RHO0, alpha=0.05, gz=-G, pref=RHO0 * c0 ** 2,
                                internal_flow=False, hg_correction=True, gtvf=True,
                                symmetric=True)
            return SchemeChooser(default='iisph', iisph=iisph, sisph=sisph)

        def configure_scheme(self):
            kw = dict(kernel=KERNEL(dim=3), dt=DT, tf=TF, adaptive_timestep=False)
            self.scheme.configure_solver(**kw)

        def create_particles(self):
            d = self.d
            h = HDX * d
            m = RHO0 * d ** 3
            n = [int(round(COLUMN[k] / d)) for k in range(3)]
            g = np.mgrid[0:n[0], 0:n[1], 0:n[2]].reshape(3, -1).astype(float)
            xf, yf, zf = [(g[k] + 0.5) * d for k in range(3)]
            # Boundary: LAYERS layers outside the floor and the four side walls.
            nt = [int(round(TANK[k] / d)) for k in range(3)]
            r = [np.arange(-LAYERS, nt[k] + LAYERS) for k in range(2)]
            rz = np.arange(-LAYERS, nt[2])
            bx, by, bz = np.meshgrid(r[0], r[1], rz, indexing='ij')
            bx, by, bz = bx.ravel(), by.ravel(), bz.ravel()
            outside = (bx < 0) | (bx >= nt[0]) | (by < 0) | (by >= nt[1]) | (bz < 0)
            xb, yb, zb = [(c[outside] + 0.5) * d for c in (bx, by, bz)]
            fluid = get_particle_array(name='fluid', x=xf, y=yf, z=zf, h=h, m=m, rho=RHO0)
            boundary = get_particle_array(name='boundary', x=xb, y=yb, z=zb, h=h, m=m,
                                          rho=RHO0)
            self.scheme.setup_properties([fluid, boundary])
            print('fluid %d, boundary %d particles' % (fluid.get_number_of_particles(),
                                                       boundary.get_number_of_particles()))
            return [fluid, boundary]

    app = MartinMoyce3D()
    app.run()


if __name__ == '__main__':
    if len(sys.argv) == 3 and sys.argv[1] == '--front':
        report(sys.argv[2])
    else:
        run()
