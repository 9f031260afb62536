#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Stiff and extreme cases, each run for real and reported as stable / caught / refused with the
step count reached; writes docs/stability.md.   tools/studies/stability_cases [--out DIR]"""

import json
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/studies/ -> the source tree
BP2D = os.path.join(ROOT, "build", "bp2d")
CUBE = os.path.join(ROOT, "cases", "cube.json")
BIAXIAL = os.path.join(ROOT, "cases", "biaxial.json")
sys.path.insert(0, os.path.join(ROOT, "tools", "python"))
import bp2d  # noqa: E402  (the command line from Python)

# (label, extra bp2d args[, case]); every run of the cube unless it names another case
CASES = [
    ("Table 1 cube, dt = 1 us", []),
    ("time step 0.99 x critical", ["--set", "solver.dt=0", "--set", "solver.dt_fraction=0.99"]),
    ("time step 1.2 x the bound, not forced", ["--set", "solver.dt=0", "--set", "solver.dt_fraction=1.2"]),
    ("time step 1.2 x the bound, --force", ["--set", "solver.dt=0", "--set", "solver.dt_fraction=1.2", "--force"]),
    ("time step 1.6 x the bound, --force", ["--set", "solver.dt=0", "--set", "solver.dt_fraction=1.6", "--force"]),
    ("time step 2.5 x the bound, --force", ["--set", "solver.dt=0", "--set", "solver.dt_fraction=2.5", "--force"]),
    ("beams 1000x stiffer (E = 28 TPa), dt = 1 us", ["--set", "materials.matrix.E=28e12", "--set", "materials.matrix.G=13e12"]),
    ("beams 1000x stiffer, default step",
     ["--set", "materials.matrix.E=28e12", "--set", "materials.matrix.G=13e12", "--set", "solver.dt=0",
      "--set", "loading.max_displacement=3e-4"]),
    ("particles 1000x lighter, dt = 1 us", ["--set", "specimen.density=7.845"]),
    ("particles 1000x lighter, default step", ["--set", "specimen.density=7.845", "--set", "solver.dt=0",
                                               "--set", "loading.max_displacement=3e-4"]),
    ("0.1 mm particles (12 across), default step",
     ["--set", "specimen.particle_diameter=1e-4", "--set", "specimen.width=1.2e-3", "--set", "specimen.height=1.2e-3",
      "--set", "loading.max_displacement=2.4e-5", "--set", "loading.velocity=0.02", "--set", "solver.dt=0"]),
    ("50 mm particles (12 across), default step",
     ["--set", "specimen.particle_diameter=0.05", "--set", "specimen.width=0.6", "--set", "specimen.height=0.6",
      "--set", "loading.max_displacement=1.2e-2", "--set", "loading.velocity=0.5", "--set", "solver.dt=0"]),
    ("500 particles wide, 1000 diameters (5 m) from the origin",
     ["--set", "specimen.width=2.5", "--set", "specimen.height=0.2", "--set", "specimen.origin_x=5",
      "--set", "specimen.origin_y=5", "--set", "loading.max_displacement=2.5e-4", "--set", "output.snapshots=0"]),
    ("500 particles wide, 10,000 diameters (50 m) from the origin",
     ["--set", "specimen.width=2.5", "--set", "specimen.height=0.2", "--set", "specimen.origin_x=50",
      "--set", "specimen.origin_y=50", "--set", "loading.max_displacement=2.5e-4", "--set", "output.snapshots=0"]),
    ("loading at 10 m/s (dynamic)", ["--set", "loading.velocity=10"]),
    ("every beam broken at once (granular collapse)",
     ["--set", "materials.matrix.tensile_strength=1", "--set", "materials.matrix.compressive_strength=1"]),
    ("strengths with extreme scatter (99 %)", ["--set", "materials.matrix.strength_scatter=0.99"]),
    ("no damping", ["--set", "solver.damping_kind=none"]),
    ("equal biaxial crush (confined), dt = 1 us", ["--set", "solver.dt=1e-6"], BIAXIAL),
    ("equal biaxial crush, 1.2 x the all-contacts bound, --force",
     ["--set", "solver.dt=0", "--set", "solver.dt_fraction=1.2", "--force"], BIAXIAL),
    ("equal biaxial crush, 0.95 x the all-contacts bound",
     ["--set", "solver.dt=0", "--set", "solver.dt_fraction=0.95"], BIAXIAL),
]


def main():
    out = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else os.path.join(ROOT, "out", "stability")
    doc = os.path.join(ROOT, "docs", "stability.md")
    t0 = time.time()
    rows = []
    for k, (label, args, *case) in enumerate(CASES):
        d = os.path.join(out, "case%02d" % k)
        try:
            bp2d.run(case[0] if case else CUBE, d, exe=BP2D, sets=["output.frames=0"], extra=args)
            code = 0
        except bp2d.RunError as e:
            code, stderr = e.code, e.stderr
        if code == 2:
            verdict, steps, note = "refused", 0, stderr.strip().replace("bp2d: error: ", "")
        else:
            s = json.load(open(os.path.join(d, "summary.json")))
            steps = s["steps"]
            if s["status"].startswith("failed"):
                verdict, note = "caught", s["status"][len("failed: "):]
            else:
                verdict = "stable"
                note = "%s; dt = %.3g s (%.2f x critical), peak %.1f MPa, %d of %d beams broken, %.1f s" % (
                    s["stop_reason"], s["dt_s"], s["dt_s"] / s["dt_enforced_limit_s"], s["peak_stress_Pa"] / 1e6,
                    s["broken_beams"], s["beams"], s["wall_s"])
        rows.append((label, verdict, steps, note))
        print("%-60s %-8s %8d" % (label, verdict, steps), flush=True)
    with open(doc, "w") as f:
        f.write("# Stability on stiff and extreme cases\n\n")
        f.write("Produced by `tools/studies/stability_cases` (%s, %.0f s): each row is a real run of `cases/cube.json` "
                "with the changes named. *stable*: the run completed; *caught*: bp2d stopped it at the step "
                "named, with the cause, keeping its outputs (exit 1); *refused*: bad input, nothing run "
                "(exit 2). The critical step is a safe bound (beams: 0.70 of the exact limit on a small block, "
                "`stability_test`; contacts are counted in every free neighbour slot), so a forced step a "
                "little over it can still be stable.\n\n"
                "**Confined specimens** (side walls: `loading.lateral_restraint`, the biaxial test) whose beams "
                "can break are also held to the *all-contacts bound* (`dt_granular_bound_s`: the same estimate "
                "for a particle that has lost every beam to contacts, dashpots included). Crushed and held "
                "together by the walls, the packing keeps all its contacts, and at a step over that bound the "
                "contact dashpots go unstable without making kinetic energy: the equal biaxial cube at 1 us "
                "(1.06 x the bound, 0.96 x the lattice's limit, the paper's material) ran to its end before this "
                "check and booked 76,000 J of dashpot dissipation against 582 J of work. The bound is an "
                "estimate, not a safe bound: over 6 seeds of `cases/biaxial.json` (bound 0.939 us) on the "
                "paper's material the crush is stable at 0.80, 0.85, 0.90 and 0.95 x it, 1 run of 7 near "
                "0.99-1.0 x went unstable, and 5 of 6 at 1.05 x; on the laboratory material it ships with, "
                "stable at 0.95 x (6 of 6), unstable in 1 of 6 at 1.0 x, 0 of 6 at 1.05 x, 5 of 6 at 1.1 x and "
                "6 of 6 at 1.2 x; the same "
                "test on the random packing of `cube_random` and `prism_restrained`'s fixed walls were stable "
                "at 1.05 x for 6 of 6 seeds. So a step near the bound can still fail; the **energy check** "
                "catches that: at every curve row the budget of `energy.csv` must close to 10 %% of the work "
                "(plus the kinetic energy of the specimen at the platen speed); the shipped cases stay under "
                "3 %% at their first rows and under 1 %% at the end. Unconfined specimens are not held to the "
                "bound (a crushed zone falls apart and loses contacts: the cube runs at 1.06 x it), and bp2d "
                "says so at the start of such a run.\n\n"
                % (time.strftime("%Y-%m-%d"), time.time() - t0))
        f.write("| case | verdict | steps | what bp2d said or measured |\n|---|---|---|---|\n")
        for label, verdict, steps, note in rows:
            f.write("| %s | %s | %d | %s |\n" % (label, verdict, steps, note.replace("|", "/")))
    print("stability: wrote %s (%.0f s)" % (doc, time.time() - t0))


if __name__ == "__main__":
    main()
