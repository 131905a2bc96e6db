"""The ``mhv`` command.

``mhv reproduce handshake|high-five|all --out DIR`` runs, per experiment of
docs/method.md §6, the whole edit on the built-in synthetic performers and writes
into ``DIR/<experiment>/``:

* ``input_a/``, ``input_b/`` and ``edited_a/``, ``edited_b/``: the videos
  (folder format of docs/format.md);
* ``report.json``: contact gap per contact frame, penetration, distortion,
  joint change, runtime, for the edit and both baselines
  (:func:`mhvlib.metrics.edit_report`);
* ``comparison_strip.png`` (the paper's figures 15 and 17: as captured,
  played simultaneously, above the edited pair), ``simultaneous_strip.png``
  (figures 13 and 16), ``bones_a.png`` / ``bones_b.png`` (figure 3),
  ``contact_gap.png`` (the edit against both baselines), ``disc_positions.png``
  and ``edited.gif``.

``mhv reproduce cmu-handshake|cmu-high-five --out DIR [--separately]`` does
the same on real motion capture (data/cmu, dressed with a procedural body):
as captured, or with B first moved, turned and time-warped (issue 6).

``mhv edit A_DIR B_DIR --commands "C0,0;C0,0" --frames 13,11 --out DIR``
does the same for any two saved videos.  ``mhv info DIR`` summarises a saved
video.  Every result folder is written to a temporary folder and renamed
into place when complete.  User errors print one line and exit with status
2; ``--debug`` shows the traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mhvlib.errors import MHVError, ParameterError

__all__ = ["main"]

EXPERIMENTS = {"handshake": "handshake", "high-five": "high_five"}
REAL = {"cmu-handshake": "cmu_handshake", "cmu-high-five": "cmu_high_five"}
"""Real motion capture (data/cmu), not part of ``all``, which is the paper's experiments."""
SKIP_POSTURE = {"high_five"}
"""The paper skipped posture editing for the high five (docs/method.md §6)."""


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _write_outputs(tmp: Path, result, report: dict, tag: str, gif: bool = True) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mhvlib.io import save_video, write_text_atomic
    from mhvlib.viz import (
        comparison_strip,
        frame_strip,
        interest_masks,
        plot_contact_gap,
        plot_disc_positions,
        render_frames,
        save_gif,
        save_image,
    )

    a, b = result.originals[0], result.originals[1]
    _progress(f"[{tag}] saving videos A ({len(a)} frames), B ({len(b)} frames) and the edited "
              f"pair ({len(result.a)} frames)")
    save_video(a, tmp / "input_a")
    save_video(b, tmp / "input_b")
    save_video(result.a, tmp / "edited_a")
    save_video(result.b, tmp / "edited_b")
    _progress(f"[{tag}] rendering strips and plots")
    hl_in = [interest_masks(a, result.interests[0]), interest_masks(b, result.interests[1])]
    save_image(frame_strip([a, b], n=6, highlight=hl_in), tmp / "simultaneous_strip.png")
    save_image(comparison_strip(result, n=6), tmp / "comparison_strip.png")
    for key, v in (("a", a), ("b", b)):
        save_image(render_frames([v], [0], colour_by_bone=True, show_skeleton=True,
                                 view=(1.0, -0.7, 0.25), title=v.name), tmp / f"bones_{key}.png")
    fig = plot_contact_gap(report)
    fig.savefig(tmp / "contact_gap.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(len(result.segment_edits), 1,
                             figsize=(7, 2.2 * len(result.segment_edits)), squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        plot_disc_positions(result, i, ax=ax)
    fig.tight_layout()
    fig.savefig(tmp / "disc_positions.png", dpi=110)
    plt.close(fig)
    if gif:
        _progress(f"[{tag}] rendering edited.gif ({len(result.a)} frames)")
        save_gif([result.a, result.b], tmp / "edited.gif",
                 highlight=[interest_masks(result.a, result.interests[0]),
                            interest_masks(result.b, result.interests[1])])
    write_text_atomic(tmp / "report.json", json.dumps(report, indent=2))


def _summary(tag: str, report: dict) -> None:
    _progress(
        f"[{tag}] {report['total_frames']} frames; max contact gap: edited "
        f"{report['after']['max_contact_gap_mm']:.2f} mm, simultaneous "
        f"{report['simultaneous']['max_contact_gap_mm']:.0f} mm, durations equalised "
        f"{report['duration_matched']['max_contact_gap_mm']:.0f} mm; max penetration "
        f"{report['after']['max_penetration_mm']:.2f} mm")


def _reproduce_one(key: str, out: Path, overwrite: bool, resolution: float | None, seed: int,
                   gif: bool, separately: bool = False) -> dict:
    from data_synth import scenarios  # the CLI is the one place mhvlib reaches data_synth
    from mhvlib.editing import EditParams, edit_pair
    from mhvlib.io import atomic_folder
    from mhvlib.metrics import edit_report

    t0 = time.perf_counter()
    what = "reading and dressing the two takes" if key in REAL else "capturing the two performers"
    _progress(f"[{key}] {what} (resolution {resolution or 'default'}) ...")
    name = {**EXPERIMENTS, **REAL}[key]
    kwargs = {"seed": seed} if resolution is None else {"seed": seed, "resolution": resolution}
    if separately:
        if key not in REAL:
            raise MHVError("--separately applies to the real takes (cmu-handshake, "
                           "cmu-high-five): the synthetic ones are captured separately already")
        kwargs["separately"] = scenarios.Separately(seed=seed)
    sc = scenarios.SCENARIOS[name](**kwargs)
    t_capture = time.perf_counter() - t0
    skip = name in SKIP_POSTURE or sc.skip_posture
    result = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1],
                       sc.lateral, sc.segments[0], sc.segments[1],
                       params=EditParams(skip_posture=skip),
                       progress=lambda m: _progress(f"[{key}] {m}"))
    _progress(f"[{key}] measuring the edit and both baselines")
    t = time.perf_counter()
    report = {"experiment": sc.name, "description": sc.description,
              **edit_report(result, sc.lateral)}
    report["runtime_s"]["metrics"] = round(time.perf_counter() - t, 3)
    report["runtime_s"]["capture"] = round(t_capture, 3)
    report["inputs"] = {
        tag: {"frames": len(v), "segment_frames": list(seg), "fps": v.fps,
              "height_m": round(float(np.ptp(v.frames[0].vertices[:, 2])), 4),
              "vertices_per_frame": [int(n) for n in v.vertex_counts()]}
        for tag, v, seg in (("a", sc.a, sc.segment_frames[0]), ("b", sc.b, sc.segment_frames[1]))
    }
    report["seed"], report["resolution"] = seed, resolution
    folder = out / (f"{key}-separately" if separately else key)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        _write_outputs(tmp, result, report, key, gif)
    _summary(key, report)
    _progress(f"[{key}] done in {time.perf_counter() - t0:.1f} s -> {folder}")
    return report


def _cmd_reproduce(args: argparse.Namespace) -> int:
    keys = list(EXPERIMENTS) if args.experiment == "all" else [args.experiment]
    out = Path(args.out)
    for key in keys:
        folder = out / (f"{key}-separately" if args.separately else key)
        if folder.exists() and not args.overwrite:
            raise MHVError(f"{folder} exists; pass --overwrite to replace it")
    for key in keys:
        _reproduce_one(key, out, args.overwrite, args.resolution, args.seed, not args.no_gif,
                       args.separately)
    return 0


def _ints(text: str | None, what: str) -> list[int] | None:
    if text is None:
        return None
    try:
        return [int(x) for x in text.replace(";", ",").split(",") if x.strip()]
    except ValueError:
        raise ParameterError(f"{what} must be comma-separated integers, got {text!r}") from None


def _floats(text: str, what: str, n: int) -> tuple[float, ...]:
    try:
        vals = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise ParameterError(f"{what} must be {n} comma-separated numbers, got {text!r}") from None
    if len(vals) != n:
        raise ParameterError(f"{what} must be {n} comma-separated numbers, got {text!r}")
    return vals


def _cmd_edit(args: argparse.Namespace) -> int:
    from mhvlib.editing import EditParams, edit_pair
    from mhvlib.interest import Interest
    from mhvlib.io import atomic_folder, load_video
    from mhvlib.metrics import edit_report

    out = Path(args.out)
    if out.exists() and not args.overwrite:
        raise MHVError(f"{out} exists; pass --overwrite to replace it")
    a, b = load_video(args.a), load_video(args.b)
    bones = tuple(x.strip() for x in args.interest.split(",") if x.strip())
    palm = _floats(args.palm_normal, "--palm-normal", 3)
    interest = Interest(bones, palm_bone=args.palm_bone or bones[-1], palm_normal=palm)
    frames = _ints(args.frames, "--frames")
    lateral: object = "palm" if args.lateral == "palm" else np.array(
        _floats(args.lateral, "--lateral", 3))
    result = edit_pair(a, b, args.commands, frames, interest, interest, lateral,
                       segments_a=_ints(args.segments_a, "--segments-a"),
                       segments_b=_ints(args.segments_b, "--segments-b"),
                       params=EditParams(skip_posture=args.skip_posture),
                       progress=lambda m: _progress(f"[edit] {m}"))
    report = {"experiment": f"{a.name} + {b.name}", **edit_report(result, lateral)}
    with atomic_folder(out, overwrite=args.overwrite) as tmp:
        _write_outputs(tmp, result, report, "edit", not args.no_gif)
    _summary("edit", report)
    _progress(f"[edit] done -> {out}")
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
    r = sub.add_parser("reproduce", help="reproduce the paper's experiments (docs/method.md §6)")
    r.add_argument("experiment", choices=[*EXPERIMENTS, "all", *REAL],
                   help="the paper's experiments (all = both), or real motion capture")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--overwrite", action="store_true", help="replace existing results")
    r.add_argument("--resolution", type=float, default=None,
                   help="marching-cubes cells per stature (default: 150; 60 for CMU takes)")
    r.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    r.add_argument("--no-gif", action="store_true", help="skip the animated GIF")
    r.add_argument("--separately", action="store_true",
                   help="real takes: move, turn and time-warp B first (issue 6, experiment 2)")
    r.set_defaults(func=_cmd_reproduce)
    e = sub.add_parser("edit", help="edit two saved videos into contact (docs/method.md §5)")
    e.add_argument("a", help="folder of video A (moved by position editing)")
    e.add_argument("b", help="folder of video B")
    e.add_argument("--commands", required=True,
                   help='one command per segment, e.g. "C0,0;C0,0"')
    e.add_argument("--frames", required=True, help="N_i per segment, e.g. 13,11")
    e.add_argument("--out", required=True, help="output folder")
    e.add_argument("--overwrite", action="store_true", help="replace an existing result")
    e.add_argument("--interest", default="r_elbow,r_wrist",
                   help="interest bones (default: r_elbow,r_wrist)")
    e.add_argument("--palm-bone", default=None, help="bone of the palm (default: last interest "
                   "bone)")
    e.add_argument("--palm-normal", default="0,0.978,-0.208",
                   help="palm normal in the palm bone's frame (default: data_synth's right hand)")
    e.add_argument("--lateral", default="palm",
                   help='side of a 0 face that touches: "palm" or x,y,z (default: palm)')
    e.add_argument("--segments-a", default=None, help="segment boundary frames of A, e.g. 11")
    e.add_argument("--segments-b", default=None, help="segment boundary frames of B")
    e.add_argument("--skip-posture", action="store_true", help="skip posture editing")
    e.add_argument("--no-gif", action="store_true", help="skip the animated GIF")
    e.set_defaults(func=_cmd_edit)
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
