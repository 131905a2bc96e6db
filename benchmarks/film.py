"""A take at film resolution, edited whole, in a process of its own (issue 16).

``python -m benchmarks.film RESOLUTION SCALE`` records the synthetic handshake's two
performers at ``RESOLUTION`` grid cells per stature (345 gives about 100k vertices a
frame) with every motion segment ``SCALE`` times longer (13 gives 299 frames of A and 363
of B), edits the pair and prints one JSON line: frames, vertices, seconds per stage, the
contact gap and the process's peak resident memory.  Its own process, so that the peak is
the take's alone (:func:`benchmarks.run.bench_film` runs it twice and compares).

The takes are recorded in ``"template"`` mode, one mesh of the rest pose skinned to every
frame, as a long take at this resolution comes (a rigged mesh driven by motion capture):
its frames share their faces and weights and are lazy (:meth:`mhvlib.video.Frame.skinned`:
a frame holds its pose and skins the rest mesh when its vertices are read), and so are the
edit's frames made from them, so the take costs its poses, not 1.6 GB of input and 1.5 GB
of output positions.  Re-meshing every frame as the captured-like mode does would take
most of the run in marching cubes and hold 600 different topologies.
"""

from __future__ import annotations

import json
import resource
import sys
import time


def _peak_mb() -> float:
    """This process's peak resident memory, MB: Linux's ``VmHWM`` (of this program alone;
    ``ru_maxrss`` also counts the parent's pages at the fork that started it, 1.5 GB under
    ``python -m benchmarks``), else ``ru_maxrss``."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run(resolution: float, scale: int) -> dict:
    """Record, edit and measure one take (see the module docstring)."""
    import numpy as np

    from data_synth import motions
    from data_synth.capture import placement, record
    from data_synth.performer import make_performer
    from mhvlib.editing import edit_pair

    t0 = time.perf_counter()
    pa = make_performer(1.80, name="A (180 cm)")
    pb = make_performer(1.55, scale=0.7, name="B (155 cm x 0.7)")
    # the handshake of data_synth.scenarios.handshake, every segment `scale` times longer
    ma = motions.handshake(pa.skeleton, (12 * scale, 11 * scale), start=(42, 30), rise=0.15,
                           fall=0.18, biases=(1.0, 0.8))
    mb = motions.handshake(pb.skeleton, (16 * scale, 12 * scale), start=(40, 40), rise=0.21,
                           fall=0.17, biases=(1.35, 1.0))
    fps = 10.0 * scale
    a = record(pa, ma, fps, "template", placement(0.0, 0.0, 0.0), 0, resolution, name="A")
    b = record(pb, mb, fps, "template", placement(1.05, -0.25, 195.0), 1, resolution, name="B")
    t_capture = time.perf_counter() - t0
    peak_capture = _peak_mb()
    t1 = time.perf_counter()
    r = edit_pair(a, b, ("C0,0", "C0,0"), (13 * scale, 11 * scale), pa.hand("r"), pb.hand("r"))
    t_edit = time.perf_counter() - t1
    vertices = int(np.mean(a.vertex_counts()))
    position_mb = sum(f.n_vertices * 24 for v in (a, b) for f in v.frames) / 2**20  # if held
    lazy = sum(f.lazy for v in r.videos for f in v.frames) / sum(len(v) for v in r.videos)
    return {"resolution": resolution, "scale": scale, "frames_in": [len(a), len(b)],
            "frames_out": len(r.a), "vertices": vertices, "capture_s": round(t_capture, 2),
            "edit_s": round(t_edit, 2),
            "stages_s": {k: round(v, 2) for k, v in r.runtime_s.items() if k != "total"},
            "max_gap_mm": round(float(r.contact_gap.max()) * 1000, 3),
            "input_positions_mb": round(position_mb, 1), "lazy_output": round(lazy, 3),
            "peak_after_capture_mb": round(peak_capture), "peak_mb": round(_peak_mb())}


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m benchmarks.film RESOLUTION SCALE", file=sys.stderr)
        return 2
    print(json.dumps(run(float(args[0]), int(args[1]))), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
