"""Speed and scale of mhvlib (issue 7): prints a table, optionally writes and compares JSON.

Run ``python -m benchmarks`` (about 3 minutes on a 2-core machine), ``python -m
benchmarks --quick`` (a smoke run on small inputs, part of the test suite),
``--json out.json`` to keep the numbers and ``--compare old.json`` to print the
ratio of every timing to an earlier run.  Every figure is the median of
several runs; every ratio is between timings taken in the same run, so the
noise of a shared machine cancels out of it.

Benchmark-only dependencies: ``ikpy`` (the IK reference); ``trimesh`` is a
project dependency.  A benchmark whose reference is missing is reported as
skipped, not failed.
"""

from __future__ import annotations

import argparse
import functools
import itertools
import json
import os
import platform
import resource
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

ROWS: list[dict] = []


def median_time(f: Callable[[], object], repeat: int = 5, warmup: int = 1) -> float:
    """Median wall time of ``f()`` over ``repeat`` runs after ``warmup`` runs, seconds."""
    for _ in range(warmup):
        f()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def alternated_medians(fs: Sequence[Callable[[], object]], repeat: int = 5, warmup: int = 1
                       ) -> list[float]:
    """Median wall times of each of ``fs``, run in turn ``repeat`` times (after ``warmup``
    rounds), seconds: a ratio between two of them is of runs minutes apart at most, where
    this shared machine's speed drifts by a third within an hour."""
    for _ in range(warmup):
        for f in fs:
            f()
    times: list[list[float]] = [[] for _ in fs]
    for _ in range(repeat):
        for f, t in zip(fs, times):
            t0 = time.perf_counter()
            f()
            t.append(time.perf_counter() - t0)
    return [float(np.median(t)) for t in times]


def row(name: str, seconds: float, ratio: float | None = None, target: str = "",
        met: bool | None = None, note: str = "") -> None:
    ROWS.append({"name": name, "seconds": seconds, "ratio": ratio, "target": target, "met": met,
                 "note": note})
    r = "" if ratio is None else f"{ratio:8.2f}"
    m = "" if met is None else ("met" if met else "NOT met")
    print(f"{name:48s} {seconds * 1000:10.2f} ms {r:>8s}  {target:22s} {m:7s} {note}",
          flush=True)


# --------------------------------------------------------------------------- 1 skinning
def bench_skinning(n: int, repeat: int) -> None:
    import scipy.sparse as sp
    from scipy.spatial.transform import Rotation

    from mhvlib.skinning import skin

    rng = np.random.default_rng(0)
    J = 22
    V = rng.normal(size=(n, 3))
    idx = np.argsort(rng.random((n, J)), axis=1)[:, :4]  # 4 distinct influences per vertex
    w = rng.random((n, 4))
    w /= w.sum(axis=1, keepdims=True)
    W = sp.csr_matrix((w.ravel(), idx.ravel(), np.arange(0, 4 * n + 1, 4)), shape=(n, J))
    M = np.tile(np.eye(4), (J, 1, 1))
    M[:, :3, :3] = Rotation.random(J, random_state=1).as_matrix()
    M[:, :3, 3] = rng.normal(size=(J, 3))
    # the memory floor: copying as many bytes as skinning reads (positions, 4 weights and
    # 4 indices per vertex), which also writes at least the bytes skinning writes
    nbytes = V.nbytes + W.data.nbytes + W.indices.nbytes
    src = np.ones(nbytes // 8)
    dst = np.empty_like(src)
    floor = median_time(lambda: np.copyto(dst, src), repeat)  # warm: its bytes stay in cache
    t_sparse = median_time(lambda: skin(V, W, M), repeat)
    t_dense = median_time(lambda: skin(V, W.toarray(), M), repeat) if n <= 200_000 else np.nan
    product = median_time(lambda: W @ M[:, :3, :].reshape(J, 12), repeat)
    row(f"skinning {n // 1000}k vertices, 4 influences (sparse)", t_sparse, t_sparse / floor,
        "<= 2x memory floor", t_sparse / floor <= 2,
        f"floor {floor * 1000:.2f} ms; sparse product alone {product / floor:.1f}x")
    row(f"skinning {n // 1000}k vertices, dense weights", t_dense, t_dense / floor)


# --------------------------------------------------------------------------- 2 ICP
def bench_icp(n: int, repeat: int) -> None:
    import trimesh

    from mhvlib.editing.position import planar_icp
    from mhvlib.transforms import Rt_to_T, rotation_z

    rng = np.random.default_rng(2)
    xy = rng.uniform(-0.3, 0.3, size=(n, 2))
    z = 0.2 * np.sin(4 * xy[:, 0]) * np.cos(3 * xy[:, 1]) + 0.1 * xy[:, 0] ** 2
    P = np.column_stack([xy, z])
    T = Rt_to_T(rotation_z(0.12), np.array([0.03, -0.02, 0.0]))
    Q = (P @ T[:3, :3].T + T[:3, 3])[rng.permutation(n)]
    ours = planar_icp(P, Q)
    t_ours = median_time(lambda: planar_icp(P, Q), repeat)

    def reference():
        return trimesh.registration.icp(P, Q, initial=np.eye(4), threshold=1e-12,
                                        max_iterations=200, reflection=False, scale=False)

    from scipy.spatial import cKDTree

    matrix, _, _ = reference()
    d, _ = cKDTree(Q).query(P @ matrix[:3, :3].T + matrix[:3, 3])
    rms_ref = float(np.sqrt(np.mean(d**2)))
    t_ref = median_time(reference, max(1, repeat // 2))
    row(f"position ICP, {n // 1000}k points (planar)", t_ours, t_ref / t_ours,
        ">= 2x faster than trimesh", t_ref / t_ours >= 2,
        f"RMS ours {ours.rms:.1e} m, trimesh {rms_ref:.1e} m, trimesh {t_ref * 1000:.0f} ms")


# --------------------------------------------------------------------------- 3 IK
def _arm():
    from mhvlib.skeleton import Skeleton

    # base -> shoulder (about z) -> elbow (about y) -> wrist (about y) -> tip
    offsets = np.array([[0, 0, 0], [0, 0, 0.0], [0.3, 0, 0], [0.25, 0, 0], [0.1, 0, 0]])
    axes = [None, 2, 1, 1, None]
    lower = np.zeros((5, 3))
    upper = np.zeros((5, 3))
    for j, ax in enumerate(axes):
        if ax is not None:
            lower[j, ax], upper[j, ax] = -np.pi, np.pi
    return Skeleton(("base", "shoulder", "elbow", "wrist", "tip"), np.array([-1, 0, 1, 2, 3]),
                    offsets, lower, upper), axes


def bench_ik(repeat: int, solves: int = 20) -> None:
    from mhvlib.ik import solve_ik

    sk, axes = _arm()
    rng = np.random.default_rng(3)
    qs = rng.uniform(-1.2, 1.2, size=(solves, 3))
    targets = []
    for q in qs:
        r = np.zeros((5, 3))
        for j, val in zip((1, 2, 3), q):
            r[j, axes[j]] = val
        targets.append(sk.fk(np.zeros(3), r)[4, :3, 3])
    start = sk.rest_pose()
    joints = ["shoulder", "elbow", "wrist"]

    def ours():
        return [solve_ik(sk, start, "tip", t, joints, tol=1e-6).residual for t in targets]

    res_ours = ours()
    t_ours = median_time(ours, repeat) / solves
    try:
        from ikpy.chain import Chain
        from ikpy.link import OriginLink, URDFLink
    except ImportError:
        row("IK, 3-joint arm (per solve)", t_ours, None, ">= 10x faster than ikpy", None,
            "ikpy not installed: pip install ikpy")
        return
    chain = Chain(name="arm", links=[
        OriginLink(),
        URDFLink("shoulder", np.zeros(3), np.zeros(3), rotation=np.array([0, 0, 1.0])),
        URDFLink("elbow", np.array([0.3, 0, 0]), np.zeros(3), rotation=np.array([0, 1.0, 0])),
        URDFLink("wrist", np.array([0.25, 0, 0]), np.zeros(3), rotation=np.array([0, 1.0, 0])),
        URDFLink("tip", np.array([0.1, 0, 0]), np.zeros(3), rotation=None, joint_type="fixed"),
    ], active_links_mask=[False, True, True, True, False])

    def reference():
        out = []
        for t in targets:
            q = chain.inverse_kinematics(target_position=t)
            out.append(float(np.linalg.norm(chain.forward_kinematics(q)[:3, 3] - t)))
        return out

    res_ref = reference()
    t_ref = median_time(reference, max(1, repeat // 2)) / solves
    row("IK, 3-joint arm (per solve)", t_ours, t_ref / t_ours, ">= 10x faster than ikpy",
        t_ref / t_ours >= 10,
        f"max residual ours {max(res_ours):.1e} m, ikpy {max(res_ref):.1e} m")


# --------------------------------------------------------------------------- 4-6 the edit
def _subdivided(video, times: int):
    """Every frame's mesh split ``times`` times at edge midpoints (weights averaged)."""
    import scipy.sparse as sp

    from mhvlib.video import Frame

    frames = []
    for f in video.frames:
        V, F, W = f.vertices, f.faces, f.weights
        for _ in range(times):
            e = np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
            key = e[:, 0] * len(V) + e[:, 1]
            uniq, inv = np.unique(key, return_inverse=True)
            ea, eb = uniq // len(V), uniq % len(V)
            mid = len(V) + inv.reshape(-1, 3)  # midpoints of edges (01, 12, 20) per face
            V = np.concatenate([V, 0.5 * (V[ea] + V[eb])])
            W = sp.vstack([W, 0.5 * (W[ea] + W[eb])], format="csr")
            a, b, c = F[:, 0], F[:, 1], F[:, 2]
            m01, m12, m20 = mid[:, 0], mid[:, 1], mid[:, 2]
            F = np.concatenate([np.stack([a, m01, m20], 1), np.stack([m01, b, m12], 1),
                                np.stack([m20, m12, c], 1), np.stack([m01, m12, m20], 1)])
        frames.append(Frame(V, F, W, f.pose))
    return video.with_frames(frames)


def bench_edit(quick: bool, repeat: int) -> float:
    from data_synth import scenarios
    from mhvlib.editing import Editor, edit_pair

    res = 45.0 if quick else 150.0
    sc = scenarios.handshake(seed=0, resolution=res)

    def run():
        return edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1])

    from mhvlib.editing.result import FACING, physical_params
    from mhvlib.metrics import edit_report

    # the physical edit (docs/method.md §5.5-5.6): the same edit with hands moved out of each
    # other, as plans and `mhv edit` run it; then with the palms turned to face as well
    def physical(params):
        return lambda: edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, sc.interests[0],
                                 sc.interests[1], params=params)

    r = run()
    t_edit, t_clear, t_face = alternated_medians(
        [run, physical(physical_params()), physical(physical_params(facing=FACING))],
        max(1, repeat // 2))  # in turn: the ratios are of runs seconds apart
    stages = ", ".join(f"{k} {v:.2f}" for k, v in r.runtime_s.items() if k != "total")
    nv = int(np.mean(sc.a.vertex_counts()))
    row(f"edit_pair handshake, res {res:g} ({nv // 1000}k vertices)", t_edit, None, "<= 0.5 s",
        t_edit <= 0.5, f"stages (s): {stages}")

    # the report: surface gaps, penetration and contact areas of the edit and both baselines
    t_report = median_time(lambda: edit_report(r), 1, warmup=0)
    row("edit_report of that edit (the report's queries)", t_report, None, "", None,
        "surface gap, penetration, contact area; search trees kept per frame")
    per_frame = t_edit / len(r.a)
    row("edit_pair handshake with clearance", t_clear, t_clear / t_edit,
        "<= 1.3x without", t_clear / t_edit <= 1.3,
        "ratio: time of the plans' and mhv edit's default / the paper's edit, run in turn")
    row("edit_pair handshake with clearance and facing", t_face, t_face / t_edit,
        "<= 1.3x without", t_face / t_edit <= 1.3,
        "ratio: with facing contact asked for (--facing 10) / the paper's edit, run in turn")

    # 5 interactive update: N_2 changes -> motion + surface of segment 2
    ed = Editor.from_videos(sc.videos, sc.interests)
    ed.edit(sc.commands, sc.disc_counts)
    lo, hi = ed.disc_ranges()[1]
    values = [n for n in range(lo, hi + 1)]
    k = [0]

    def update():
        k[0] += 1
        ed.forget(("motion", "surface"), segment=1)  # so that it really re-runs
        ed.edit(sc.commands, (sc.disc_counts[0], values[k[0] % len(values)]))
        assert ed.ran == ["motion 2", "surface 2"], ed.ran

    t_upd = median_time(update, repeat)
    row("widget update after an N_2 change", t_upd, None, "<= 50 ms", t_upd <= 0.05,
        "motion editing + surface generation of segment 2, no rendering")

    # 5a a face change of segment 1: position editing and everything after it run again
    cmds = [list(sc.commands), [str(sc.commands[0]).replace(",0", ",+", 1), *sc.commands[1:]]]
    turn = [0]

    def face_change():
        turn[0] += 1
        ed.forget()  # as the first time each face is chosen (later ones hit the caches):
        for per_end in ed.mhvs:  # the MHVs' envelopes near the contact points too
            for m in per_end:
                m._cache.clear()
        ed.edit(cmds[turn[0] % 2], sc.disc_counts)

    t_face = median_time(face_change, max(1, repeat // 2))
    row("widget update after a face change", t_face, None, "<= 700 ms", t_face <= 0.7,
        f"{cmds[0][0]} <-> {cmds[1][0]}: position, posture, motion, surface; no rendering")

    # 5b the editor panel: N_2 changes and the panel draws it (its figures, the 3D view)
    from mhvlib.viz.widgets import EditorPanel, controls_for

    panel = EditorPanel(ed, controls_for(sc.commands, sc.disc_counts))
    drawn = [0]

    def redraw():
        drawn[0] += 1
        panel.sliders[1].value = values[drawn[0] % len(values)]

    t_panel = median_time(redraw, repeat, warmup=len(values))  # every N_2 edited once first
    row("widget panel redraw after an N_2 change", t_panel, None, "<= 250 ms", t_panel <= 0.25,
        "the edit cached; gap and disc figures drawn and PNG-encoded, no browser; frame 0 "
        "shown (segment 1: its picture and depth kept)")
    # a frame inside segment 2, which every N_2 change makes again (not its last frame: the
    # segment's last disc does not depend on N_2, and its depth would be kept)
    panel.frame.value = panel.frame.max - 2
    t_panel2 = median_time(redraw, repeat, warmup=1)
    row("  the same, frame shown in the changed segment", t_panel2, None, "", None,
        "the 3D frame rendered and its penetration measured again too")

    # 6 scaling in vertices: the same edit with every mesh subdivided
    if not quick:
        times = {}
        for level in (0, 1):  # 2 would be ~300k vertices: dense weights need ~3 GB
            a, b = _subdivided(sc.a, level), _subdivided(sc.b, level)
            nv = int(np.mean(a.vertex_counts()))
            times[nv] = median_time(lambda a=a, b=b: edit_pair(
                a, b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1]), 1, warmup=0)
            row(f"edit_pair handshake, {nv // 1000}k vertices per frame", times[nv],
                times[nv] / t_edit)
        nvs = sorted(times)
        for x, y in itertools.pairwise(nvs):
            growth = (times[y] / times[x]) / (y / x)
            row(f"  scaling {x // 1000}k -> {y // 1000}k vertices", times[y], growth,
                "time ratio / size ratio <= 1.1", growth <= 1.1)
    return per_frame


def bench_group(quick: bool, repeat: int) -> None:
    """A three-performer edit (``data_synth.groups.high_five_and_shoulder``: A and B high-five,
    C lays a hand on B's shoulder) against the sum of its two pairwise edits: the same two
    contacts edited each on its own, as captured (issue 15: ``<= 1.5x``)."""
    from data_synth.groups import high_five_and_shoulder
    from mhvlib.editing.group import contact_editor, edit_group
    from mhvlib.editing.result import physical_params

    sc = high_five_and_shoulder(resolution=45.0 if quick else 150.0)
    perfs, p = sc.performers(), physical_params()
    first, second = sc.contacts

    def group():
        return edit_group(perfs, sc.contacts, sc.disc_counts, p, stays=sc.stays)

    def pairwise():
        contact_editor(perfs, first).edit(first.commands, sc.disc_counts, p)
        ed = contact_editor(perfs, second)
        ed.edit(second.commands, [lo for lo, _ in ed.disc_ranges()], p)

    reps = max(repeat // 2, 2)
    t_group, t_pairs = median_time(group, reps), median_time(pairwise, reps)
    ratio = t_group / t_pairs
    row("group edit, three performers (two contacts)", t_group, ratio,
        "<= 1.5x the pairwise sum", ratio <= 1.5,
        f"pairwise edits {t_pairs:.2f} s; high five + hand on shoulder")


def bench_reproduce(runs: int = 3) -> None:
    """``mhv reproduce all`` from the command line, as a user runs it (figures, report): the
    median of ``runs`` runs (one run of 20 s on this shared machine was 0.8-1.2x the next)."""
    import os
    import subprocess
    import sys
    import tempfile

    env = {"VTK_DEFAULT_OPENGL_WINDOW": "vtkEGLRenderWindow", "MPLBACKEND": "Agg", **os.environ}
    times = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "mhvlib.cli", "reproduce", "all", "--out", out],
                           check=True, capture_output=True, env=env)
            times.append(time.perf_counter() - t0)
    t = float(np.median(times))
    row("mhv reproduce all (wall time)", t, None, "<= 15 s", t <= 15,
        f"both paper experiments: capture, edit, report, figures, GIF, GLB, MP4; median of "
        f"{runs} runs ({', '.join(f'{x:.1f}' for x in times)} s)")


def bench_browser() -> None:
    """The editor panel in JupyterLab in headless Chromium: an N_2 change until the page shows
    it (:func:`benchmarks.browser.time_panel`)."""
    import tempfile

    from benchmarks.browser import missing, time_panel

    why = missing()
    if why is not None:
        print(f"{'widget in JupyterLab (browser)':48s} not run: {why}", flush=True)
        return
    for frame, name, note in (
            (None, "widget in JupyterLab: N_2 change until shown", "frame 0 shown (segment 1)"),
            (20, "  the same, frame shown in the changed segment", "frame 20: the 3D view too")):
        with tempfile.TemporaryDirectory() as work:
            t = float(np.median(time_panel(Path(work), frame=frame)))
        row(name, t, None, "<= 250 ms" if frame is None else "",
            t <= 0.25 if frame is None else None,
            f"{note}; text, gap and disc plots changed in the page")


def _cycles(sc, cycles: int):
    """``cycles`` handshake takes end to end, with their segment boundaries and commands."""
    from mhvlib.video import concatenate

    a = concatenate([sc.a] * cycles, shared_boundary=True)
    b = concatenate([sc.b] * cycles, shared_boundary=True)
    ba = [k * (len(sc.a) - 1) + x for k in range(cycles) for x in (0, 11)][1:]
    bb = [k * (len(sc.b) - 1) + x for k in range(cycles) for x in (0, 15)][1:]
    return a, b, ba, bb, list(sc.commands) * cycles, list(sc.disc_counts) * cycles


def _edit_cycles(sc, take: tuple, out: list) -> None:
    """One edit of a take of :func:`_cycles`, kept as ``out[0]``."""
    from mhvlib.editing import edit_pair

    a, b, ba, bb, cmds, ns = take
    out[:] = [edit_pair(a, b, cmds, ns, sc.interests[0], sc.interests[1], segments_a=ba,
                        segments_b=bb)]


def bench_frames(quick: bool) -> None:
    """Scaling in frames: a take of k handshake cycles (2 segments each), edited whole."""
    from data_synth import scenarios

    sc = scenarios.handshake(seed=0, resolution=45.0)
    times = {}
    for cycles in ((1, 2) if quick else (1, 4, 12)):
        take = _cycles(sc, cycles)
        a, b = take[:2]
        out = []
        edit = functools.partial(_edit_cycles, sc, take, out)
        t = median_time(edit, 1 if quick else 3, warmup=0)  # one run alone was 0.7-1.4x
        n = len(out[-1].a)
        times[n] = t
        row(f"edit_pair, {len(a)}+{len(b)} input frames -> {n}", t)
    ns = sorted(times)
    for x, y in itertools.pairwise(ns):
        growth = (times[y] / times[x]) / (y / x)
        row(f"  scaling {x} -> {y} output frames", times[y], growth,
            "time ratio / size ratio <= 1.1", growth <= 1.1)


def bench_long(frames: int = 1000) -> None:
    """A take of ``frames`` frames per performer (handshake cycles), edited whole: memory."""
    from data_synth import scenarios
    from mhvlib.editing import edit_pair

    sc = scenarios.handshake(seed=0, resolution=45.0)
    a, b, ba, bb, cmds, ns = _cycles(sc, int(np.ceil((frames - 1) / (len(sc.a) - 1))))
    t0 = time.perf_counter()
    r = edit_pair(a, b, cmds, ns, sc.interests[0], sc.interests[1], segments_a=ba, segments_b=bb)
    row(f"long take: {len(a)}+{len(b)} frames -> {len(r.a)}", time.perf_counter() - t0, None,
        "fits in memory", True, f"peak memory {peak_memory_mb():.0f} MB, max gap "
        f"{r.contact_gap.max() * 1000:.2f} mm")


def _film(resolution: float, scale: int) -> dict:
    """One run of :mod:`benchmarks.film` in a process of its own (its peak memory alone)."""
    import subprocess

    out = subprocess.run([sys.executable, "-m", "benchmarks.film", str(resolution), str(scale)],
                         check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_film() -> None:
    """A take at film resolution (about 100k vertices, 300 frames a performer), edited whole,
    against a quarter of its frames and a quarter of its vertices: time and peak memory."""
    full = _film(345.0, 13)
    frames = _film(345.0, 3)
    vertices = _film(172.0, 13)
    size = full["frames_out"] * full["vertices"]
    stages = ", ".join(f"{k} {v:.1f}" for k, v in full["stages_s"].items())
    row(f"film take: {full['vertices'] // 1000}k vertices, {'+'.join(map(str, full['frames_in']))}"
        f" frames -> {full['frames_out']}", full["edit_s"], None, "<= 2 GB peak",
        full["peak_mb"] <= 2048,
        f"peak {full['peak_mb']} MB (the two inputs' positions, were they held, "
        f"{full['input_positions_mb']:.0f} MB; {full['peak_after_capture_mb']} MB after capture;"
        f" output frames lazy {100 * full['lazy_output']:.0f} %); stages (s): {stages}; "
        f"max gap {full['max_gap_mm']:.2f} mm; capture {full['capture_s']:.0f} s")
    for small, what in ((frames, "frames"), (vertices, "vertices")):
        ratio = size / (small["frames_out"] * small["vertices"])
        growth = (full["edit_s"] / small["edit_s"]) / ratio
        row(f"  scaling in {what}: {small['frames_out']} x {small['vertices'] // 1000}k -> "
            f"{full['frames_out']} x {full['vertices'] // 1000}k", full["edit_s"], growth,
            "time ratio / size ratio <= 1.1", growth <= 1.1,
            f"{small['edit_s']:.1f} s, peak {small['peak_mb']} MB")


def peak_memory_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="small inputs: a smoke run (~30 s)")
    p.add_argument("--json", help="write the table as JSON here")
    p.add_argument("--compare", help="a JSON of an earlier run: print time ratios to it")
    p.add_argument("--long", action="store_true",
                   help="also edit a 1000-frame take and report peak memory (~2 minutes)")
    p.add_argument("--film", action="store_true",
                   help="also edit a take of 100k vertices x 300 frames, in processes of their "
                        "own, with its scaling and peak memory (~2 minutes)")
    args = p.parse_args(argv)
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    repeat = 3 if args.quick else 7
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}")
    print(f"{'benchmark':48s} {'median':>13s} {'ratio':>8s}  {'target':22s} {'':7s} notes")
    t0 = time.perf_counter()
    bench_skinning(10_000 if args.quick else 100_000, repeat)
    bench_icp(2_000 if args.quick else 10_000, repeat)
    bench_ik(repeat, 5 if args.quick else 20)
    bench_edit(args.quick, repeat)
    bench_group(args.quick, repeat)
    bench_frames(args.quick)
    if not args.quick:
        bench_browser()
        bench_reproduce()
    if args.long:
        bench_long()
    if args.film:
        bench_film()
    print(f"peak memory {peak_memory_mb():.0f} MB; whole run {time.perf_counter() - t0:.0f} s")
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": ROWS, "peak_memory_mb": peak_memory_mb()},
                                              indent=2), encoding="utf-8")
    if args.compare:
        old = {r["name"]: r for r in json.loads(Path(args.compare).read_text())["rows"]}
        print("\ncompared with", args.compare)
        for r in ROWS:
            if r["name"] in old and old[r["name"]]["seconds"]:
                print(f"{r['name']:48s} {r['seconds'] / old[r['name']]['seconds']:6.2f}x the time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
