"""The Python module against the library's own contract: the relief command's results, points read
in place, errors, and the GIL released while a frame runs. scripts/test_python.sh runs these
after `pip install .`, with RELIEF_CLI naming the relief command that scripts/build.sh built."""
import json
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import relief

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cli():
    path = os.environ.get("RELIEF_CLI")
    if path is None:
        path = REPO / "build" / "src" / "cli" / "relief"
        if not path.exists():
            pytest.skip("no relief command built (set RELIEF_CLI)")
    assert pathlib.Path(path).exists(), f"RELIEF_CLI={path} does not exist"
    return str(path)


@pytest.fixture(scope="module")
def drive():
    return relief.simulate("complex", seed=3, sensor="os1-64", frames=6)


def without_timing(frame):
    return {k: v for k, v in frame.items() if k != "timing_ms"}


def test_a_sequence_gives_what_relief_detect_gives(cli, tmp_path, drive):
    seq = tmp_path / "seq"
    subprocess.run([cli, "simulate", "--scene", "complex", "--seed", "3", "--frames", "6", "--out", str(seq)],
                   check=True, capture_output=True)
    subprocess.run([cli, "detect", "--sequence", str(seq), "--json", str(tmp_path / "det.json")], check=True)
    expected = json.loads((tmp_path / "det.json").read_text())["frames"]

    data = relief.read_sequence(seq)
    pipeline = relief.Pipeline()
    frames = []
    for i, (cloud, pose, stamp, name) in enumerate(zip(data["clouds"], data["poses"], data["stamps"], data["files"])):
        frames.append(pipeline.process(cloud, pose, stamp=stamp).to_dict(index=i, source=name))
    assert len(frames) == 6
    assert any(f["obstacles"] for f in frames)
    assert [without_timing(f) for f in frames] == [without_timing(f) for f in expected]

    # relief.simulate makes exactly what `relief simulate` wrote.
    assert all(np.array_equal(a, b) for a, b in zip(drive["scans"], data["clouds"]))
    assert all(np.array_equal(a, b) for a, b in zip(drive["poses"], data["poses"]))
    assert all(np.array_equal(a, b) for a, b in zip(drive["true_poses"], data["true_poses"]))
    assert drive["truth"] == data["truth"]


def test_obstacles_carry_the_json_fields(drive):
    pipeline = relief.Pipeline({"robot.sensor_height": drive["sensor_height"]})
    for scan, pose, stamp in zip(drive["scans"], drive["poses"], drive["stamps"]):
        frame = pipeline.process(scan, pose, stamp=stamp)
    assert frame.positives and frame.negatives
    as_json = frame.to_dict()["obstacles"]
    boxes = [o for o in as_json if o["type"] == "positive"]
    holes = [o for o in as_json if o["type"] == "negative"]
    for box, j in zip(frame.positives, boxes):
        assert list(box.center) == j["center"] and box.length == j["length"] and box.width == j["width"]
        assert box.height == j["height"] and box.yaw == j["yaw"] and box.footprint.tolist() == j["footprint"]
        assert box.crossable == j["crossable"] and box.reason == j["reason"] and box.to_dict() == j
    for hole, j in zip(frame.negatives, holes):
        assert hole.edge_center.tolist() == j["edge_center"] and hole.edge.tolist() == j["edge"]
        assert hole.depth == j["depth"] and hole.edge_width == j["edge_width"] and hole.to_dict() == j
    assert frame.counters["points_used"] > 20000
    assert set(frame.timing_ms) >= {"mapping", "ground", "cluster", "positive", "negative", "total"}


def test_points_are_read_in_place(drive):
    scan = drive["scans"][0]  # (N, 4) float32 x y z intensity
    assert relief._relief._points_view(scan) == (scan.ctypes.data, len(scan), 16, "float32")
    # A strided view of wider rows: the view's address and stride are the array's own.
    rows = np.hstack([scan.astype(np.float64), np.ones((len(scan), 1))])  # (N, 5) float64
    xyz = rows[:, :3]
    assert not xyz.flags.c_contiguous
    assert relief._relief._points_view(xyz) == (rows.ctypes.data, len(scan), 40, "float64")
    every_other = scan[::2]
    assert relief._relief._points_view(every_other) == (scan.ctypes.data, len(every_other), 32, "float32")
    # float64 points are rounded to float as they are read: the same map and obstacles as float32.
    a, b = relief.Pipeline(), relief.Pipeline()
    pose = drive["poses"][0]
    fa, fb = a.process(scan, pose), b.process(xyz, pose)
    assert without_timing(fa.to_dict()) == without_timing(fb.to_dict())
    la, lb = a.map_layers(), b.map_layers()
    assert all(np.array_equal(la[k], lb[k], equal_nan=True) for k in la)


def test_bad_arrays_and_poses_raise_value_error(drive):
    pipeline = relief.Pipeline()
    scan, pose = drive["scans"][0], drive["poses"][0]
    with pytest.raises(ValueError, match="float32 or float64"):
        pipeline.process(scan.astype(np.int32), pose)
    with pytest.raises(ValueError, match="columns"):
        pipeline.process(scan[:, :2], pose)
    with pytest.raises(ValueError, match="dimensions"):
        pipeline.process(scan[:, 0], pose)
    with pytest.raises(ValueError, match="consecutive"):
        pipeline.process(np.asfortranarray(scan[:, :3]), pose)
    with pytest.raises(ValueError, match="stride"):
        pipeline.process(scan[::-1], pose)
    with pytest.raises(ValueError, match="numpy array"):
        pipeline.process([[1.0, 2.0, 3.0]], pose)
    with pytest.raises(ValueError, match="T_world_sensor"):
        pipeline.process(scan, np.eye(3))
    bad = pose.copy()
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="NaN or Inf"):
        pipeline.process(scan, bad)
    with pytest.raises(ValueError, match="covariance"):
        pipeline.process(scan, pose, covariance=np.eye(3))
    with pytest.raises(ValueError, match="ground.th_dsit"):
        relief.Pipeline({"ground.th_dsit": 0.05})
    with pytest.raises(ValueError, match="robot.body"):
        relief.Pipeline({"robot.body": [1, 0, 0, 0, 1, 1]})
    # Nothing above touched the map.
    assert pipeline.map_info()["known_cells"] == 0
    # The library's own errors are relief.Error (a RuntimeError): a stamp that goes back.
    pipeline.process(scan, pose, stamp=1.0)
    with pytest.raises(relief.Error, match="stamp"):
        pipeline.process(scan, pose, stamp=0.5)


def test_configuration_keys_and_files(tmp_path):
    p = relief.Pipeline({"ground.th_dist": 0.07, "robot.body": [-1, -1, -1, 1, 1, 0.1], "threads": 1},
                        sensor="vlp16")
    config = p.config()
    assert config["ground.th_dist"] == "0.07" and config["sensor.name"] == "vlp16"
    assert [float(v) for v in config["robot.body"].split(",")] == [-1, -1, -1, 1, 1, 0.1]
    (tmp_path / "c.yaml").write_text("ground:\n  th_dist: 0.06\n")
    assert relief.Pipeline(config_file=tmp_path / "c.yaml").config()["ground.th_dist"] == "0.06"
    # numpy scalars, as values read from arrays come
    numpy_values = relief.Pipeline({"cluster.min_cells": np.int64(4), "ground.th_dist": np.float32(0.25)}).config()
    assert numpy_values["cluster.min_cells"] == "4" and numpy_values["ground.th_dist"] == "0.25"
    keys = [key for key, _, _ in relief.parameters()]
    assert "mapper.clear_margin" in keys and set(keys) == set(config)


def test_map_layers(drive):
    pipeline = relief.Pipeline()
    for scan, pose, stamp in zip(drive["scans"], drive["poses"], drive["stamps"]):
        frame = pipeline.process(scan, pose, stamp=stamp)
    info, layers = pipeline.map_info(), pipeline.map_layers()
    n = info["size"]
    assert all(v.shape == (n, n) for v in layers.values())
    assert np.count_nonzero(~np.isnan(layers["height"])) == info["known_cells"] > 10000
    cls, label = layers["class"], layers["label"]
    assert set(np.unique(cls)) <= {relief.UNKNOWN, relief.GROUND, relief.ABOVE, relief.BELOW}
    assert np.all(label[cls != relief.ABOVE] == -1)
    # Every box stands on obstacle cells: the cell under its centre, in the map's [iy, ix] order.
    x0, _, y0, _ = info["extent"]
    for box in frame.positives:
        ix, iy = int((box.center[0] - x0) / info["resolution"]), int((box.center[1] - y0) / info["resolution"])
        assert np.any(cls[iy - 2:iy + 3, ix - 2:ix + 3] == relief.ABOVE)
        assert layers["cost"][iy, ix] == (50 if box.crossable else 100)
    cost = layers["cost"]
    assert cost.dtype == np.int8 and set(np.unique(cost)) <= {-1, 0, 50, 100}
    assert np.all(cost[cls == relief.GROUND] >= 0) and np.count_nonzero(cost == -1) > 0


def test_read_cloud(tmp_path):
    points = np.array([[1, 2, 3, 0.5], [4, 5, 6, 0.25]], dtype=np.float32)
    points.tofile(tmp_path / "a.bin")
    cloud = relief.read_cloud(tmp_path / "a.bin")
    assert cloud.fields == ["x", "y", "z", "intensity"] and np.array_equal(cloud.points, points)
    (tmp_path / "b.bin").write_bytes(b"\0" * 15)
    with pytest.raises(relief.Error, match="b.bin"):
        relief.read_cloud(tmp_path / "b.bin")


def test_two_pipelines_in_two_threads_give_what_one_thread_gives(drive):
    def run():
        p = relief.Pipeline()
        return [p.process(s, T, stamp=t).to_dict() for s, T, t in zip(drive["scans"], drive["poses"], drive["stamps"])]

    alone = [without_timing(f) for f in run()]
    results = [None, None]

    def worker(k):
        results[k] = [without_timing(f) for f in run()]

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0] == alone and results[1] == alone


def test_the_gil_is_released_while_a_frame_runs(drive):
    # A frame of 42 scans at once (1.3 million points) runs for a good fraction of a second. If
    # process() held the GIL, this thread could not run at all while it does; with it released
    # it never waits long. Not a timing of relief: a gap as long as half the call means it held on.
    big = np.vstack(drive["scans"] * 7)
    pipeline = relief.Pipeline({"input.max_points": 1e7})
    span = {}

    def work():
        span["start"] = time.perf_counter()
        pipeline.process(big, drive["poses"][0])
        span["end"] = time.perf_counter()

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)  # needs the GIL again to return
    worker.join()
    inside = [t for t in ticks if span["start"] < t < span["end"]]
    gaps = np.diff([span["start"]] + inside + [span["end"]])
    assert len(inside) > 100
    assert gaps.max() < 0.5 * (span["end"] - span["start"])


def test_the_opencl_backend_gives_what_the_cpu_gives(drive):
    # The module carries the OpenCL backend when CMake found OpenCL (CI: PoCL). A build without it
    # says so in its error; any other failure is a failure.
    try:
        gpu = relief.Pipeline({"backend": "opencl"})
    except relief.Error as e:
        if "no OpenCL support" in str(e):
            pytest.skip(str(e))
        raise
    cpu = relief.Pipeline({"backend": "cpu"})
    for scan, pose, stamp in zip(drive["scans"], drive["poses"], drive["stamps"]):
        a, b = cpu.process(scan, pose, stamp=stamp), gpu.process(scan, pose, stamp=stamp)
        assert without_timing(a.to_dict()) == without_timing(b.to_dict())
