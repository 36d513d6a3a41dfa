"""The files of a simulated block (``roorient simulate --block --out-dir DIR``), which
``roorient bundle DIR/observations.csv --control DIR/control.csv [--centres
DIR/centres.csv]`` reads directly:

* ``observations.csv``: the long form (``roorient.io.observations``) photo, point, x, y,
  sigma (mm, reduced to the principal point), with ``# focal:`` and ``# unit: mm``;
* ``control.csv``: point, X, Y, Z, sx, sy, sz, role (m; no sigmas when held fixed);
* ``centres.csv`` (with GNSS centres): photo, X, Y, Z, sx, sy, sz (m);
* ``truth-points.csv``: point, X, Y, Z; ``truth-photos.csv``: photo, X, Y, Z, omega, phi,
  kappa (radians, M = R3(kappa) R2(phi) R1(omega), object to image).

This module makes the files' texts; the command writes each with the one writer of
every file roorient writes (``roorient.cli.writer.Output``: a temporary beside it,
renamed on success and removed on failure, an existing file's permissions kept).
"""

from __future__ import annotations

from roorient.bundle.simulate import SimBlock


def block_files(sim: SimBlock, sigma_image: float) -> dict[str, str]:
    """The files of the block (see the module docstring): name -> text; ``sigma_image``
    (mm) is every observation's sigma."""
    files: dict[str, str] = {}
    o = sim.obs
    lines = [f"# focal: {sim.c:g}", "# unit: mm", "photo,point,x,y,sigma"]
    lines += [f"{ph},{pt},{x:.7f},{y:.7f},{sigma_image:g}"
              for ph, pt, x, y in zip(o.photos, o.points, o.x, o.y)]
    files["observations.csv"] = "\n".join(lines) + "\n"
    c = sim.control
    if c.sigma is None:
        rows = ["point,X,Y,Z,role"] + [f"{p},{x:.5f},{y:.5f},{z:.5f},{r}" for p, (x, y, z), r
                                       in zip(c.points, c.xyz, c.roles)]
    else:
        rows = ["point,X,Y,Z,sx,sy,sz,role"] + [
            f"{p},{x:.5f},{y:.5f},{z:.5f},{s[0]:g},{s[1]:g},{s[2]:g},{r}"
            for p, (x, y, z), s, r in zip(c.points, c.xyz, c.sigma, c.roles)]
    files["control.csv"] = "\n".join(rows) + "\n"
    if sim.centres_obs is not None:
        g = sim.centres_obs
        assert g.sigma is not None
        rows = ["photo,X,Y,Z,sx,sy,sz"] + [
            f"{p},{x:.5f},{y:.5f},{z:.5f},{s[0]:g},{s[1]:g},{s[2]:g}"
            for p, (x, y, z), s in zip(g.points, g.xyz, g.sigma)]
        files["centres.csv"] = "\n".join(rows) + "\n"
    files["truth-points.csv"] = "\n".join(
        ["point,X,Y,Z"] + [f"{p},{x:.5f},{y:.5f},{z:.5f}"
                           for p, (x, y, z) in zip(sim.points, sim.xyz)]) + "\n"
    files["truth-photos.csv"] = "\n".join(
        ["photo,X,Y,Z,omega,phi,kappa"] + [
            f"{p},{x:.5f},{y:.5f},{z:.5f},{a[0]:.10f},{a[1]:.10f},{a[2]:.10f}"
            for p, (x, y, z), a in zip(sim.photos, sim.centres, sim.angles)]) + "\n"
    return files
