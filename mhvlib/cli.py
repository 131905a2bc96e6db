"""The ``mhv`` command.

``mhv reproduce handshake|high-five|all --out DIR`` writes, per experiment of
METHOD.md §6, the two separately captured input videos (folder format of
docs/format.md), a frame strip of them played simultaneously (the paper's
figures 13 and 16), a strip of each performer coloured by bone (figure 3),
and ``report.json`` with what was measured on the inputs.  The editing stages
(issue 4) extend this output with the edited sequences.

``mhv info DIR`` summarises a saved video.  User errors print one line and
exit with status 2; ``--debug`` shows the traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mhvlib.errors import MHVError

__all__ = ["main"]

EXPERIMENTS = {"handshake": "handshake", "high-five": "high_five"}


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _reproduce_one(key: str, out: Path, overwrite: bool, resolution: float, seed: int) -> dict:
    from data_synth import scenarios  # the CLI is the one place mhvlib reaches data_synth
    from mhvlib.io import atomic_folder, save_video
    from mhvlib.viz import frame_strip, render_frames, save_image

    t0 = time.perf_counter()
    _progress(f"[{key}] capturing the two performers (resolution {resolution:g}) ...")
    sc = scenarios.SCENARIOS[EXPERIMENTS[key]](seed=seed, resolution=resolution)
    t_capture = time.perf_counter() - t0
    with atomic_folder(out / key, overwrite=overwrite) as tmp:
        _progress(f"[{key}] saving videos A ({len(sc.a)} frames) and B ({len(sc.b)} frames)")
        save_video(sc.a, tmp / "input_a")
        save_video(sc.b, tmp / "input_b")
        _progress(f"[{key}] rendering frame strips")
        hl = [[sc.interest_a.vertex_mask(f, sc.a.skeleton, i) for i, f in enumerate(sc.a)],
              [sc.interest_b.vertex_mask(f, sc.b.skeleton, i) for i, f in enumerate(sc.b)]]
        save_image(frame_strip([sc.a, sc.b], n=6, highlight=hl), tmp / "simultaneous_strip.png")
        for tag, v in (("a", sc.a), ("b", sc.b)):
            save_image(render_frames([v], [0], colour_by_bone=True, show_skeleton=True,
                                     view=(1.0, -0.7, 0.25), title=v.name),
                       tmp / f"bones_{tag}.png")
        report = {
            "experiment": sc.name,
            "description": sc.description,
            "stage": "inputs",
            "commands": list(sc.commands),
            "frames_per_segment": list(sc.n_frames),
            "inputs": {
                tag: {
                    "frames": len(v),
                    "segment_frames": list(seg),
                    "fps": v.fps,
                    "height_m": float(np.ptp(v.frames[0].vertices[:, 2])),
                    "vertices_per_frame": [int(n) for n in v.vertex_counts()],
                }
                for tag, v, seg in (("a", sc.a, sc.segment_frames_a),
                                    ("b", sc.b, sc.segment_frames_b))
            },
            "runtime_s": {"capture": t_capture, "total": time.perf_counter() - t0},
        }
        (tmp / "report.json").write_text(json.dumps(report, indent=2), encoding="utf-8")
    _progress(f"[{key}] done in {report['runtime_s']['total']:.1f} s -> {out / key}")
    return report


def _cmd_reproduce(args: argparse.Namespace) -> int:
    keys = list(EXPERIMENTS) if args.experiment == "all" else [args.experiment]
    out = Path(args.out)
    for key in keys:
        if (out / key).exists() and not args.overwrite:
            raise MHVError(f"{out / key} exists; pass --overwrite to replace it")
    for key in keys:
        _reproduce_one(key, out, args.overwrite, args.resolution, args.seed)
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from mhvlib.io import load_video

    v = load_video(args.folder)
    counts = v.vertex_counts()
    print(f"{v.name}: {len(v)} frames at {v.fps:g} fps ({v.duration:.2f} s), "
          f"{v.skeleton.n_joints} joints, {counts.min()}-{counts.max()} vertices per frame")
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mhv", description=__doc__.split("\n\n")[0])
    p.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("reproduce", help="reproduce the paper's experiments (METHOD.md §6)")
    r.add_argument("experiment", choices=[*EXPERIMENTS, "all"])
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--overwrite", action="store_true", help="replace existing results")
    r.add_argument("--resolution", type=float, default=150.0,
                   help="marching-cubes cells per stature (default: 150)")
    r.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    r.set_defaults(func=_cmd_reproduce)
    i = sub.add_parser("info", help="summarise a saved video folder")
    i.add_argument("folder")
    i.set_defaults(func=_cmd_info)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``mhv``; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        return int(args.func(args))
    except MHVError as exc:
        if args.debug:
            raise
        print(f"mhv: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
