"""relief: obstacle detection for robots on rough ground (docs/python.md).

    import relief
    p = relief.Pipeline({"robot.sensor_height": 0.8})
    frame = p.process(points, T_world_sensor, stamp=t)   # points: (N, >=3) float32/float64, not copied
    for box in frame.positives: print(box.center, box.length, box.width, box.height, box.crossable)
    layers = p.map_layers()                               # dict of (size, size) numpy arrays
"""
from ._relief import (  # noqa: F401
    Cloud,
    Error,
    Frame,
    Negative,
    Pipeline,
    Positive,
    Trench,
    parameters,
    read_cloud,
    read_sequence,
    scene_names,
    sensor_names,
    simulate,
)

# Values of map_layers()["class"].
UNKNOWN, GROUND, ABOVE, BELOW = 0, 1, 2, 3

__all__ = [
    "Cloud", "Error", "Frame", "Negative", "Pipeline", "Positive", "Trench", "parameters", "read_cloud",
    "read_sequence", "scene_names", "sensor_names", "simulate", "UNKNOWN", "GROUND", "ABOVE", "BELOW",
]
