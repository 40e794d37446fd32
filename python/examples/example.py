#!/usr/bin/env python3
"""obspace from Python, end to end (docs/python.md): samples of three sensor-family obstacles,
their spaces from three methods, a certificate for nn, a collision field, and a picture.

Usage: PYTHONPATH=build/python /usr/bin/python3 python/examples/example.py [OUT.png]
"""

import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import obspace

ALPHA = 0.9
out = sys.argv[1] if len(sys.argv) > 1 else "python_example.png"

# 1. Samples: 100 positions of each of three obstacles of the sensor family (seeded draws).
obstacles = [obspace.families.sample("sensor", instance_seed=k, n=100, seed=1) for k in (3, 5, 9)]
# place them side by side, 14 m apart, as one would in a scene
obstacles = [s - s.mean(axis=0) + [14.0 * k, 0.0] for k, s in enumerate(obstacles)]

# 2. Spaces from three methods; nn runs all three obstacles in one batched forward pass.
spaces = {
    "bb": [obspace.generate(s, ALPHA, "bb") for s in obstacles],
    "ilp": [obspace.generate(s, ALPHA, "ilp") for s in obstacles],
    "nn": obspace.generate_batch(obstacles, ALPHA, "nn", family="sensor"),
}
for method, row in spaces.items():
    print("%-4s mean area %6.1f m^2" % (method, np.mean([s.area for s in row])))

# 3. A certificate for nn on the sensor family (a small calibration here; docs/certificates.md
#    uses K = 100 under the training-conditional rule), applied to nn's spaces.
cert = obspace.certify("nn", "sensor", alphas=(ALPHA,), rule="marginal", delta=0.1,
                       calibration=40, truth=5000, seed=1)
print(cert.guarantee)
certified = [cert.apply(s, family="sensor") for s in spaces["nn"]]

# 4. A collision field over the certified spaces for a 1.5 m ego, queried on a grid.
field = obspace.Field(certified, radius=1.5)
xs, ys = np.meshgrid(np.linspace(-8, 36, 221), np.linspace(-11, 11, 111))
grid = np.column_stack([xs.ravel(), ys.ravel()])
clearance = field.clearance(grid).reshape(xs.shape)
a, b = np.array([[-7.0, 8.0], [-7.0, -9.0]]), np.array([[35.0, 8.0], [35.0, 4.0]])
print("straight paths free:", field.segments_free(a, b))

# 5. The picture.
fig, ax = plt.subplots(figsize=(10, 5.4), dpi=110)
c = ax.contourf(xs, ys, np.clip(clearance, -2, 8), levels=21, cmap="Greys_r", alpha=0.5)
fig.colorbar(c, ax=ax, label="clearance of the certified nn spaces [m]")
colours = {"bb": "tab:orange", "ilp": "tab:green", "nn": "tab:blue"}
for method, row in spaces.items():
    for k, s in enumerate(row):
        for part in s.parts:
            closed = np.vstack([part, part[:1]])
            ax.plot(closed[:, 0], closed[:, 1], color=colours[method], lw=1.4,
                    label=method if k == 0 else None)
for k, s in enumerate(certified):
    for part in s.parts:
        closed = np.vstack([part, part[:1]])
        ax.plot(closed[:, 0], closed[:, 1], color="tab:blue", lw=1.4, ls="--",
                label="nn, certified (x%.2f)" % s.certified_scale if k == 0 else None)
for s in obstacles:
    ax.scatter(s[:, 0], s[:, 1], s=5, color="black", zorder=3)
for (x0, y0), (x1, y1), free in zip(a, b, field.segments_free(a, b)):
    ax.plot([x0, x1], [y0, y1], color="tab:purple" if free else "tab:red", lw=1,
            label="free path" if free else "blocked path")
ax.set_aspect("equal")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.set_title("obspace %s from Python: spaces at alpha = %.1f of three sensor obstacles" % (
    obspace.__version__, ALPHA))
handles, labels = ax.get_legend_handles_labels()
unique = dict(zip(labels, handles))
ax.legend(unique.values(), unique.keys(), loc="lower right", fontsize=8, ncol=3)
fig.tight_layout()
fig.savefig(out)
print("wrote", out)
