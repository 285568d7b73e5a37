#!/usr/bin/env python3
"""manifold3d oracle for lathe: one process runs a whole batch of boolean cases.

Usage:
  manifold_oracle.py batch BATCH_FILE [--reps K] [--no-components] [--ops union,intersection,difference]
      For every case in BATCH_FILE: the metrics of both inputs, then the operations (default: union,
      intersection and difference), one JSON object per line on stdout.
  manifold_oracle.py sphere N OUT_FILE
      Writes a batch with one case: Manifold.sphere(1, N) and a copy moved by (0.5, 0.3, 0.2),
      exported with to_mesh64() so lathe reads the very same f64 mesh.
  manifold_oracle.py results BATCH_FILE OUT_FILE
      Writes manifold3d's union, intersection and difference of every case as a batch whose case
      "NAME/OP" holds the result as mesh a (mesh b empty). For testing the harness itself.
  manifold_oracle.py memory BATCH_FILE CASE_INDEX OP
      Peak resident memory of one boolean (VmHWM after resetting it, minus VmRSS before), in KiB.

Batch file format (all integers little-endian):
  magic   8 bytes  b"LATHEMB1"
  u32     number of cases
  per case:
    u32 + bytes   case name (UTF-8)
    mesh a, mesh b, each:
      u64 vertex count V, u64 triangle count T,
      V*3 f64 positions (x, y, z), T*3 u32 vertex indices (counter-clockwise from outside)

Output lines (JSON):
  {"case": i, "name": ..., "mesh": "a"|"b", "status": ..., "volume": ..., "area": ..., "genus": ...,
   "num_tri": ...}
  {"case": i, "name": ..., "op": "union"|"intersection"|"difference", "status": ..., "volume": ...,
   "area": ..., "genus": ..., "num_tri": ..., "components": ..., "time_ms": [...]}
genus is manifold3d's (1 - chi/2 over the whole mesh); time_ms holds one boolean time per repetition,
the operation forced inside the timed region (num_tri() evaluates the lazy CSG tree).
"""

import json
import struct
import sys
import time

import numpy as np
import manifold3d

MAGIC = b"LATHEMB1"
OPS = [
    ("union", lambda a, b: a + b),
    ("intersection", lambda a, b: a ^ b),
    ("difference", lambda a, b: a - b),
]


def read_batch(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != MAGIC:
        raise SystemExit(f"{path}: not a lathe mesh batch (bad magic)")
    pos = 8
    (count,) = struct.unpack_from("<I", data, pos)
    pos += 4
    cases = []
    for _ in range(count):
        (name_len,) = struct.unpack_from("<I", data, pos)
        pos += 4
        name = data[pos : pos + name_len].decode("utf-8")
        pos += name_len
        meshes = []
        for _ in range(2):
            nv, nt = struct.unpack_from("<QQ", data, pos)
            pos += 16
            verts = np.frombuffer(data, dtype="<f8", count=nv * 3, offset=pos).reshape(nv, 3)
            pos += nv * 24
            tris = np.frombuffer(data, dtype="<u4", count=nt * 3, offset=pos).reshape(nt, 3)
            pos += nt * 12
            meshes.append((verts, tris))
        cases.append((name, meshes[0], meshes[1]))
    return cases


def write_batch(path, cases):
    with open(path, "wb") as f:
        f.write(MAGIC)
        f.write(struct.pack("<I", len(cases)))
        for name, a, b in cases:
            raw = name.encode("utf-8")
            f.write(struct.pack("<I", len(raw)))
            f.write(raw)
            for verts, tris in (a, b):
                verts = np.ascontiguousarray(verts, dtype="<f8")
                tris = np.ascontiguousarray(tris, dtype="<u4")
                f.write(struct.pack("<QQ", verts.shape[0], tris.shape[0]))
                f.write(verts.tobytes())
                f.write(tris.tobytes())


def to_manifold(mesh):
    verts, tris = mesh
    # Writable copies: the binding rejects the read-only views that np.frombuffer returns.
    m64 = manifold3d.Mesh64(
        vert_properties=np.array(verts, dtype=np.float64, order="C"),
        tri_verts=np.array(tris, dtype=np.uint64, order="C"),
    )
    return manifold3d.Manifold(m64)


def status_name(m):
    return str(m.status()).split(".")[-1]


def metrics(m):
    return {
        "status": status_name(m),
        "volume": m.volume(),
        "area": m.surface_area(),
        "genus": m.genus(),
        "num_tri": m.num_tri(),
    }


def run_batch(path, reps, components, ops):
    out = sys.stdout
    for i, (name, a, b) in enumerate(read_batch(path)):
        ma, mb = to_manifold(a), to_manifold(b)
        for label, m in (("a", ma), ("b", mb)):
            out.write(json.dumps({"case": i, "name": name, "mesh": label, **metrics(m)}) + "\n")
        for op_name, op in [o for o in OPS if o[0] in ops]:
            times = []
            result = None
            for _ in range(reps):
                t0 = time.perf_counter()
                result = op(ma, mb)
                result.num_tri()
                times.append((time.perf_counter() - t0) * 1000.0)
            rec = {"case": i, "name": name, "op": op_name, **metrics(result), "time_ms": times}
            if components:
                rec["components"] = len(result.decompose())
            out.write(json.dumps(rec) + "\n")
        out.flush()


def sphere_batch(n, path):
    s = manifold3d.Manifold.sphere(1.0, n)
    t = s.translate((0.5, 0.3, 0.2))

    write_batch(path, [(f"spheres-{n}", export(s), export(t))])


def export(m):
    mesh = m.to_mesh64()
    return (np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts))


def results_batch(path, out_path):
    empty = (np.zeros((0, 3)), np.zeros((0, 3), dtype=np.uint32))
    out = []
    for name, a, b in read_batch(path):
        ma, mb = to_manifold(a), to_manifold(b)
        for op_name, op in OPS:
            out.append((f"{name}/{op_name}", export(op(ma, mb)), empty))
    write_batch(out_path, out)


def vm_kib(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise SystemExit(f"/proc/self/status has no {field}")


def memory(path, index, op_name):
    name, a, b = read_batch(path)[index]
    ma, mb = to_manifold(a), to_manifold(b)
    ma.num_tri()
    mb.num_tri()
    op = dict(OPS)[op_name]
    before = vm_kib("VmRSS")
    # Resets VmHWM to the current RSS (Linux >= 4.0), so the peak below is the boolean's own.
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    result = op(ma, mb)
    result.num_tri()
    peak = vm_kib("VmHWM")
    print(json.dumps({"name": name, "op": op_name, "rss_before_kib": before, "peak_kib": peak,
                      "delta_kib": peak - before, "num_tri": result.num_tri()}))


def main(argv):
    if len(argv) >= 2 and argv[0] == "batch":
        reps = 1
        if "--reps" in argv:
            reps = int(argv[argv.index("--reps") + 1])
        ops = [o[0] for o in OPS]
        if "--ops" in argv:
            ops = argv[argv.index("--ops") + 1].split(",")
            unknown = [o for o in ops if o not in dict(OPS)]
            if unknown:
                raise SystemExit(f"unknown operations {unknown}")
        run_batch(argv[1], max(reps, 1), "--no-components" not in argv, ops)
    elif len(argv) == 3 and argv[0] == "sphere":
        sphere_batch(int(argv[1]), argv[2])
    elif len(argv) == 3 and argv[0] == "results":
        results_batch(argv[1], argv[2])
    elif len(argv) == 4 and argv[0] == "memory":
        memory(argv[1], int(argv[2]), argv[3])
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
