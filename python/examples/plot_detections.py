"""Scene -> detections -> picture, with no files in between: a simulated drive through the
"complex" scene (boxes, a rock and a pit), relief's map and what it found on it.

    pip install ".[examples]"      # matplotlib
    python python/examples/plot_detections.py docs/python.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import relief  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "detections.png"
drive = relief.simulate("complex", seed=3, sensor="os1-64", frames=20)
pipeline = relief.Pipeline({"robot.sensor_height": drive["sensor_height"]})
for scan, pose, stamp in zip(drive["scans"], drive["poses"], drive["stamps"]):
    frame = pipeline.process(scan, pose, stamp=stamp)

info, layers = pipeline.map_info(), pipeline.map_layers()
height = layers["height"] + info["height_origin"]
fig, ax = plt.subplots(figsize=(7, 6))
terrain = plt.get_cmap("terrain").copy()
terrain.set_bad("0.85")  # unknown cells (NaN): never seen
image = ax.imshow(height, origin="lower", extent=info["extent"], cmap=terrain, vmin=-0.3, vmax=0.8)
fig.colorbar(image, ax=ax, label="height (m)")
below = np.ma.masked_where(layers["class"] != relief.BELOW, np.ones_like(height))
ax.imshow(below, origin="lower", extent=info["extent"], cmap="autumn", alpha=0.6)

for box in frame.positives:
    corners = np.vstack([box.footprint, box.footprint[:1]])
    ax.plot(corners[:, 0], corners[:, 1], color="red" if not box.crossable else "orange", lw=2)
    ax.annotate(f"{box.length:.2f} x {box.width:.2f} x {box.height:.2f} m", box.center[:2], fontsize=7)
for hole in list(frame.negatives) + list(frame.trenches):
    ax.plot(hole.edge[:, 0], hole.edge[:, 1], color="magenta", lw=3)
    label = f"depth {hole.depth:.2f} m" if isinstance(hole, relief.Negative) else f"span {hole.span:.2f} m"
    ax.annotate(label, hole.edge_center, fontsize=7, color="magenta")
for truth in drive["truth"]:
    if truth["type"] == "positive":
        corners = np.array(truth["footprint"] + truth["footprint"][:1])
        ax.plot(corners[:, 0], corners[:, 1], "k--", lw=1)
path = np.array([p[:2, 3] for p in drive["poses"]])
ax.plot(path[:, 0], path[:, 1], "b.-", ms=3, label="robot")
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.set_title(f"relief: boxes {len(frame.positives)}, holes {len(frame.negatives)}, "
             f"trenches {len(frame.trenches)} (dashed: truth; grey: unknown)")
ax.legend(loc="lower left")
fig.savefig(out, dpi=110, bbox_inches="tight")
print(f"wrote {out}: {frame}")
