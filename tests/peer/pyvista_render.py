"""Peer for `lathe bench render`: the same meshes rendered by pyvista/VTK (Mesa software GL).

Reads a batch written by lathe: a JSON manifest on argv[1] naming raw little-endian files
(f32 positions xyz, u32 triangle indices) plus the camera and light, renders each scene at the
given size with shadows on, and prints one JSON object per scene with the median frame time.
Run under Xvfb (`xvfb-run -a`) when there is no display.
"""
import json
import sys
import time

import numpy as np
import pyvista as pv


def load(entry):
    pts = np.fromfile(entry["positions"], dtype="<f4").reshape(-1, 3)
    tris = np.fromfile(entry["triangle_indices"], dtype="<u4").reshape(-1, 3)
    faces = np.hstack([np.full((len(tris), 1), 3, dtype=np.int64), tris.astype(np.int64)]).ravel()
    return pv.PolyData(pts, faces)


def bench(scene, width, height, frames):
    mesh = load(scene)
    pl = pv.Plotter(off_screen=True, window_size=(width, height), lighting="none")
    cam = scene["camera"]
    light = pv.Light(light_type="scene light")
    d = np.array(scene["light_direction"], dtype=float)
    light.position = tuple(-d * 100.0)
    light.focal_point = (0.0, 0.0, 0.0)
    light.positional = False
    light.intensity = 0.85
    pl.add_light(light)
    pl.add_mesh(mesh, color=(0.6, 0.6, 0.6), smooth_shading=True, ambient=0.2)
    g = scene["ground"]
    ground = pv.Plane(center=g["center"], direction=(0, 1, 0), i_size=g["size"], j_size=g["size"])
    pl.add_mesh(ground, color=(0.45, 0.45, 0.42), ambient=0.2)
    pl.enable_shadows()
    pl.camera.position = cam["position"]
    pl.camera.focal_point = cam["target"]
    pl.camera.up = cam["up"]
    pl.camera.view_angle = cam["fov_y_deg"]
    pl.show(auto_close=False)
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        pl.render()
        pl.screenshot(return_img=True)  # read the pixels back, as lathe hands out a frame
        times.append((time.perf_counter() - t0) * 1e3)
    pl.close()
    times.sort()
    return times[len(times) // 2]


def main():
    with open(sys.argv[1]) as f:
        batch = json.load(f)
    for scene in batch["scenes"]:
        ms = bench(scene, batch["width"], batch["height"], batch["frames"])
        print(json.dumps({"triangles": scene["triangles"], "peer_ms": ms}), flush=True)


if __name__ == "__main__":
    main()
