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
  ``contact_gap.png`` (the edit against both baselines), ``disc_positions.png``,
  ``edited.gif`` and ``edited.mp4``;
* ``edited.glb``: the edited pair as an animated glTF binary (Blender, web viewers).

``mhv reproduce cmu-handshake|cmu-high-five --out DIR [--separately]`` does
the same on real motion capture (data/cmu, dressed with a procedural body):
as captured, or with B first moved, turned and time-warped (issue 6).
``mhv reproduce hands-on-shoulders|two-handed-handshake|two-handed-reach|high-five-and-shoulder|
three-way-high-five|shoulder-rub|cmu-shoulder-rub`` edits a scene of more hands or people
(:mod:`mhvlib.cli_groups`).

``mhv edit A B --commands "C0,0;C0,0" --disc-counts 13,11 --out DIR`` does
the same for any two takes: saved video folders or BVH files (dressed with a
procedural body on the fly), each with an optional frame range
(``--range-a 120:420``) and its hand found by name unless ``--interest`` says.
``mhv plan A B --interaction handshake --out plan.json`` finds the phases, commands
and ``N_i`` of two takes from their own motion (docs/method.md §7.2); ``mhv edit A B
--interaction handshake`` edits by that plan, ``mhv edit A B --plan plan.json`` by a
saved (and perhaps changed) one.
``mhv import TAKE.bvh --out DIR [--fps 30] [--frames 120:420]`` turns a BVH
take into a video folder; ``mhv info DIR_OR_BVH`` summarises either.  Every
result folder is written to a temporary folder and renamed into place when
complete.  User errors print one line and exit with status
2; ``--debug`` shows the traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mhvlib.cli_groups import GROUP_SCENES, reproduce_group
from mhvlib.errors import MHVError, MHVWarning, ParameterError

__all__ = ["main"]

EXPERIMENTS = {"handshake": "handshake", "high-five": "high_five"}
REAL = {"cmu-handshake": "cmu_handshake", "cmu-high-five": "cmu_high_five"}
"""Real motion capture (data/cmu), not part of ``all``, which is the paper's experiments."""
BEYOND = {"hand-on-shoulder": "hand_on_shoulder"}
"""Synthetic interactions the paper did not edit, not part of ``all``; edited as plans edit
(clearance on, docs/method.md §5.5)."""
SKIP_POSTURE = {"high_five"}
"""The paper skipped posture editing for the high five (docs/method.md §6)."""


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _write_outputs(tmp: Path, result, report: dict, tag: str, gif: bool = True) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mhvlib.io import save_video, write_glb, write_text_atomic
    from mhvlib.viz import (
        FrameRenderer,
        comparison_strip,
        frame_strip,
        interest_masks,
        plot_contact_gap,
        plot_disc_positions,
        render_animation,
        render_frames,
        save_gif,
        save_image,
        save_mp4,
    )

    a, b = result.originals[0], result.originals[1]
    _progress(f"[{tag}] saving videos A ({len(a)} frames), B ({len(b)} frames) and the edited "
              f"pair ({len(result.a)} frames)")
    save_video(a, tmp / "input_a")
    save_video(b, tmp / "input_b")
    save_video(result.a, tmp / "edited_a")
    save_video(result.b, tmp / "edited_b")
    _progress(f"[{tag}] rendering strips and plots")
    with FrameRenderer() as window:  # one window for every picture: its shaders compiled once
        hl_in = [interest_masks(a, result.interests[0]), interest_masks(b, result.interests[1])]
        save_image(frame_strip([a, b], n=6, highlight=hl_in, window=window),
                   tmp / "simultaneous_strip.png")
        save_image(comparison_strip(result, n=6, window=window), tmp / "comparison_strip.png")
        for key, v in (("a", a), ("b", b)):
            save_image(render_frames([v], [0], colour_by_bone=True, show_skeleton=True,
                                     view=(1.0, -0.7, 0.25), title=v.name, window=window),
                       tmp / f"bones_{key}.png")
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
        _progress(f"[{tag}] writing edited.glb (an animated glTF: Blender, web viewers)")
        write_glb(tmp / "edited.glb", list(result.videos))
        if gif:
            _progress(f"[{tag}] rendering edited.gif and edited.mp4 ({len(result.a)} frames)")
            images = render_animation(list(result.videos),
                                      highlight=[interest_masks(v, it) for v, it in
                                                 zip(result.edited, result.interests)],
                                      window=window)
            save_gif(list(result.videos), tmp / "edited.gif", images=images)
            save_mp4(images, tmp / "edited.mp4", result.a.fps)
    write_text_atomic(tmp / "report.json", json.dumps(report, indent=2))


def _summary(tag: str, report: dict) -> None:
    _progress(
        f"[{tag}] {report['total_frames']} frames; max contact gap: edited "
        f"{report['after']['max_contact_gap_mm']:.2f} mm, simultaneous "
        f"{report['simultaneous']['max_contact_gap_mm']:.0f} mm, durations equalised "
        f"{report['duration_matched']['max_contact_gap_mm']:.0f} mm; max penetration "
        f"{report['after']['max_penetration_mm']:.2f} mm")
    v = report.get("verdict")
    if v is not None:
        _progress(f"[{tag}] verdict: {'good' if v['passed'] else 'NOT GOOD'}")
        for c in v["checks"]:
            _progress(f"[{tag}]   {'pass' if c['passed'] else 'FAIL'}  {c['name']}: "
                      f"{c['value']:.4g} {c['unit']} (at most {c['threshold']:g})")
        for w in v["warnings"]:
            _progress(f"[{tag}]   WARNING  {w}")
        for n in v.get("notes", ()):
            _progress(f"[{tag}]   note  {n}")


def _reproduce_one(key: str, out: Path, overwrite: bool, resolution: float | None, seed: int,
                   gif: bool, separately: bool = False) -> dict:
    from data_synth import scenarios  # the CLI is the one place mhvlib reaches data_synth
    from mhvlib.editing import EditParams, edit_pair
    from mhvlib.editing.result import physical_params
    from mhvlib.io import atomic_folder
    from mhvlib.metrics import edit_report
    from mhvlib.verdict import verdict

    t0 = time.perf_counter()
    what = "reading and dressing the two takes" if key in REAL else "capturing the two performers"
    _progress(f"[{key}] {what} (resolution {resolution or 'default'}) ...")
    name = {**EXPERIMENTS, **REAL, **BEYOND}[key]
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
                       params=(physical_params(skip_posture=skip) if key in {**REAL, **BEYOND}
                               else EditParams(skip_posture=skip)),  # the paper's edit
                       progress=lambda m: _progress(f"[{key}] {m}"))
    _progress(f"[{key}] measuring the edit and both baselines")
    t = time.perf_counter()
    report = {"experiment": sc.name, "description": sc.description,
              **edit_report(result, sc.lateral)}
    report["verdict"] = verdict(result, report).as_dict()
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
    good = True
    for key in keys:
        if key in GROUP_SCENES:
            report = reproduce_group(key, out, args.overwrite, args.resolution, args.seed,
                                     not args.no_gif, args.separately)
            good &= bool(report["passed"])
            continue
        report = _reproduce_one(key, out, args.overwrite, args.resolution, args.seed,
                                not args.no_gif, args.separately)
        good &= bool(report["verdict"]["passed"])
    return 1 if args.strict and not good else 0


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


_FLAGS = {"segments_a": "--segments-a", "segments_b": "--segments-b", "n_frames": "--disc-counts",
          "N_i": "N_i (--disc-counts)"}


def _flag_names(message: str) -> str:
    """A library message with its parameter names turned into this command's flags."""
    for name, flag in _FLAGS.items():
        message = message.replace(f"({name}", f"({flag}").replace(f" {name} ", f" {flag} ")
        message = message.replace(f"{name} /", f"{flag} /").replace(f"/ {name})", f"/ {flag})")
    return message


def _frame_range(text: str | None, n: int, flag: str) -> tuple[int, int]:
    """``"A:B"`` (B exclusive, either may be empty) as ``(start, stop)`` within ``n`` frames."""
    if text is None:
        return 0, n
    start, sep, stop = text.partition(":")
    try:
        a = int(start) if start.strip() else 0
        b = int(stop) if stop.strip() else n
    except ValueError:
        raise ParameterError(f"{flag} must be A:B (frames A to B-1), got {text!r}") from None
    if not sep or not 0 <= a < b <= n or b - a < 2:
        raise ParameterError(f"{flag} {text!r} is not a range of at least 2 of the {n} frames "
                             f"(0:{n}); write A:B with 0 <= A < B <= {n}")
    return a, b


DRESSINGS = {"captured": "captured-like", "rigged": "template"}
"""``--dress``: a BVH take's body meshed on its own every frame (as real 3D video), or one
mesh skinned to every frame (lazy frames: a long take in little memory)."""


def _load_take(path: str, fps: float | None, frames: str | None, flag: str,
               resolution: float, seed: int, dressing: str = "captured"):
    """A Video3D from a video folder or a BVH file (dressed), cut to its frame range."""
    from mhvlib.io import load_video

    p = Path(path)
    if p.suffix.lower() != ".bvh":
        video = load_video(p)
        a, b = _frame_range(frames, len(video), flag)
        video = video if (a, b) == (0, len(video)) else video[a:b]
        if fps is not None and abs(fps - video.fps) > 1e-9:
            from mhvlib.resample import resample_video

            _progress(f"[{p.name}] resampling {len(video)} frames from {video.fps:g} to "
                      f"{fps:g} fps (the nearest captured mesh, skinned to slerped poses)")
            video = resample_video(video, fps)
        return video
    from data_synth.dress import dress  # the CLI is the one place mhvlib reaches data_synth
    from mhvlib.io import read_bvh
    from mhvlib.resample import resample_poses, resample_times

    with warnings.catch_warnings():  # said below, once, as this command's own lines
        warnings.simplefilter("ignore", MHVWarning)
        m = read_bvh(p, drop_tpose=None)
    for key, said in m.assumed.items():
        _progress(f"[{p.name}] assumed {key}: {said}")
    a, b = _frame_range(frames, m.n_frames, flag)
    root, rot = m.root_positions[a:b], m.rotations[a:b]
    rate = m.fps if fps is None else float(fps)
    if abs(rate - m.fps) > 1e-9:
        root, rot = resample_poses(root, rot, m.fps, resample_times(b - a, m.fps, rate))
    _progress(f"[{p.name}] dressing {len(root)} frames at {rate:g} fps (resolution "
              f"{resolution:g}, {dressing})")
    return dress(m.skeleton, root, rot, rate, DRESSINGS[dressing], seed=seed,
                 resolution=resolution, name=p.stem)


def _interest(video, bones: str | None, palm_bone: str | None, palm_normal: str | None):
    from mhvlib.interest import Interest, find_hand

    if bones is None:
        return find_hand(video.skeleton)
    names = tuple(x.strip() for x in bones.split(",") if x.strip())
    palm = None if palm_normal is None else _floats(palm_normal, "--palm-normal", 3)
    return Interest(names, palm_bone=palm_bone or names[-1], palm_normal=palm)


def _thresholds(pairs: Sequence[str] | None):
    """``["penetration_mm=3", ...]`` as :class:`mhvlib.verdict.Thresholds`."""
    from dataclasses import fields

    from mhvlib.verdict import Thresholds

    names = [f.name for f in fields(Thresholds)]
    values = {}
    for pair in pairs or []:
        name, _, value = pair.partition("=")
        if name not in names:
            raise ParameterError(f"--threshold {name}: unknown; one of {', '.join(names)}")
        try:
            values[name] = float(value)
        except ValueError:
            raise ParameterError(f"--threshold {pair!r}: the value must be a number") from None
    return Thresholds(**values)


def _takes(args: argparse.Namespace) -> list:
    """Takes A and B loaded, cut to their ranges and brought to one frame rate."""
    from mhvlib.plan import common_rate

    any_bvh = any(Path(x).suffix.lower() == ".bvh" for x in (args.a, args.b))
    fps = args.fps if args.fps is not None else (30.0 if any_bvh else None)
    videos = [_load_take(path, fps, rng, flag, args.resolution, args.seed + k, args.dress)
              for k, (path, rng, flag) in enumerate(((args.a, args.range_a, "--range-a"),
                                                     (args.b, args.range_b, "--range-b")))]
    # two folders at two rates: B follows A
    return common_rate(videos, progress=lambda m: _progress(f"[takes] {m}"))


def _interests(args: argparse.Namespace, videos: list) -> list | None:
    """The interests the flags name, or None when none does (the template's parts then)."""
    if not (args.interest or args.interest_a or args.interest_b or args.palm_normal):
        if args.hand is None:
            return None
        from mhvlib.interest import find_hand

        return [find_hand(v.skeleton, args.hand) for v in videos]
    return [_interest(v, bones or args.interest, args.palm_bone, args.palm_normal)
            for v, bones in zip(videos, (args.interest_a, args.interest_b))]


def _lateral(args: argparse.Namespace, videos: list, interests: list) -> object:
    from mhvlib.editing.scene import auto_laterals

    if args.lateral == "auto":  # the palm where the interest knows it, else towards the partner
        return auto_laterals(videos, interests)
    if args.lateral == "palm":
        return "palm"
    return np.array(_floats(args.lateral, "--lateral", 3))


def _find_plan(args: argparse.Namespace, videos: list):
    from mhvlib.plan import make_plan

    interests = _interests(args, videos)
    lateral = "auto" if args.lateral == "auto" else _lateral(args, videos, interests or [])
    plan = make_plan(videos, args.interaction, interests, lateral, tempo=args.tempo)
    for line in str(plan).splitlines():
        _progress(f"[plan] {line}")
    return plan


def _cmd_plan(args: argparse.Namespace) -> int:
    from mhvlib.plan import save_plan

    plan = _find_plan(args, _takes(args))
    if args.out:
        save_plan(plan, args.out)
        _progress(f"[plan] written to {args.out}; edit it, then: mhv edit A B --plan "
                  f"{args.out} --out DIR")
    return 0


def _cmd_edit(args: argparse.Namespace) -> int:
    from mhvlib.editing import edit_pair
    from mhvlib.editing.result import physical_params
    from mhvlib.io import atomic_folder, write_text_atomic
    from mhvlib.metrics import edit_report
    from mhvlib.plan import edit_plan, load_plan
    from mhvlib.verdict import verdict

    given = [f for f, v in (("--commands", args.commands), ("--interaction", args.interaction),
                            ("--plan", args.plan)) if v is not None]
    if len(given) != 1:
        raise ParameterError("say what to edit with one of --interaction NAME (the plan is "
                             "found), --plan plan.json, or --commands with --disc-counts; got "
                             + (", ".join(given) or "none"))
    if args.commands is not None and args.disc_counts is None:
        raise ParameterError("--commands needs --disc-counts (N_i per segment, e.g. 13,11)")
    if args.commands is None and (args.disc_counts or args.segments_a or args.segments_b):
        raise ParameterError(f"{given[0]} sets the segments and N_i; --disc-counts and "
                             "--segments-a/-b go with --commands (or edit the plan's JSON)")
    out = Path(args.out)
    if out.exists() and not args.overwrite:
        raise MHVError(f"{out} exists; pass --overwrite to replace it")
    videos = _takes(args)
    params = physical_params(args.clearance, args.facing, skip_posture=args.skip_posture)

    def progress(message: str) -> None:
        _progress(f"[edit] {message}")

    plan = None
    try:
        if args.commands is None:
            plan = _find_plan(args, videos) if args.plan is None else load_plan(args.plan)
            result = edit_plan(videos, plan, params, progress)
        else:
            interests = (_interests(args, videos)
                         or [_interest(v, None, None, None) for v in videos])
            result = edit_pair(videos[0], videos[1], args.commands,
                               _ints(args.disc_counts, "--disc-counts"), interests[0],
                               interests[1], _lateral(args, videos, interests),
                               segments_a=_ints(args.segments_a, "--segments-a"),
                               segments_b=_ints(args.segments_b, "--segments-b"),
                               params=params, progress=progress)
    except MHVError as exc:
        raise type(exc)(_flag_names(str(exc))) from None
    report = {"experiment": f"{videos[0].name} + {videos[1].name}", **edit_report(result)}
    report["verdict"] = verdict(result, report, _thresholds(args.threshold)).as_dict()
    with atomic_folder(out, overwrite=args.overwrite) as tmp:
        _write_outputs(tmp, result, report, "edit", not args.no_gif)
        if plan is not None:
            write_text_atomic(tmp / "plan.json", json.dumps(plan.as_dict(), indent=2) + "\n")
    _summary("edit", report)
    _progress(f"[edit] done -> {out}")
    return 1 if args.strict and not report["verdict"]["passed"] else 0


def _cmd_import(args: argparse.Namespace) -> int:
    from mhvlib.io import save_video

    out = Path(args.out)
    if out.exists() and not args.overwrite:
        raise MHVError(f"{out} exists; pass --overwrite to replace it")
    if Path(args.take).suffix.lower() != ".bvh":
        raise ParameterError(f"{args.take}: mhv import reads BVH takes (a .bvh file)")
    video = _load_take(args.take, args.fps, args.frames, "--frames", args.resolution, args.seed,
                       args.dress)
    save_video(video, out, overwrite=args.overwrite)  # atomic
    counts = video.vertex_counts()
    _progress(f"[import] {len(video)} frames at {video.fps:g} fps, {counts.min()}-{counts.max()} "
              f"vertices per frame -> {out}")
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from mhvlib.io import load_video, read_bvh

    path = Path(args.folder)
    if path.suffix.lower() == ".bvh":
        with warnings.catch_warnings():  # printed below as lines of the summary
            warnings.simplefilter("ignore", MHVWarning)
            m = read_bvh(path, drop_tpose=None)
        P = m.joint_positions()
        print(f"{path.name}: BVH take, {m.n_frames} frames at {m.fps:g} fps "
              f"({max(m.n_frames - 1, 0) / m.fps:.2f} s), {m.skeleton.n_joints} joints "
              f"(end sites included), unit {m.scale:g} m, up {m.up}"
              + (f", {float(np.ptp(P[0, :, 2])):.2f} m tall in frame 0" if m.n_frames else ""))
        for key, said in m.assumed.items():
            print(f"  assumed {key}: {said}")
        return 0
    v = load_video(path)
    counts = v.vertex_counts()
    lazy = sum(f.lazy for f in v.frames)
    bases = len({id(f.recipe()[0]) for f in v.frames if f.lazy})
    print(f"{v.name}: {len(v)} frames at {v.fps:g} fps ({v.duration:.2f} s), "
          f"{v.skeleton.n_joints} joints, {counts.min()}-{counts.max()} vertices per frame"
          + (f"; {lazy} of them skinned from {bases} mesh{'es' if bases > 1 else ''} when read "
             "(a rigged take)" if lazy else ""))
    return 0


def _dress_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dress", choices=tuple(DRESSINGS), default="captured",
                   help="a BVH take's body: meshed on its own every frame, as real 3D video "
                        "(captured, the default), or one mesh skinned to every frame, whose "
                        "frames are made when read (rigged: a long take in little memory, "
                        "saved as recipes)")


def _take_arguments(e: argparse.ArgumentParser, resolution: float = 60.0) -> None:
    """The arguments that say which takes, which frames and which hands (edit and plan)."""
    e.add_argument("a", help="take A (moved by position editing): a video folder or a .bvh file")
    e.add_argument("b", help="take B: a video folder or a .bvh file")
    e.add_argument("--range-a", default=None, help="frames of A to use, A:B (B exclusive)")
    e.add_argument("--range-b", default=None, help="frames of B to use, A:B (B exclusive)")
    e.add_argument("--fps", type=float, default=None,
                   help="frame rate both takes are resampled to (default: 30 with a BVH take; "
                        "else A's)")
    e.add_argument("--resolution", type=float, default=resolution,
                   help=f"cells per stature of the body dressed on a BVH take (default: "
                        f"{resolution:g})")
    e.add_argument("--seed", type=int, default=0, help="random seed of the dressing (default: 0)")
    _dress_argument(e)
    e.add_argument("--interest", default=None,
                   help="interest bones of both takes, e.g. r_elbow,r_wrist (default: each "
                        "take's right forearm and hand, found by name)")
    e.add_argument("--hand", default=None, choices=("right", "left"),
                   help="the hand that touches in both takes, found by name (default: the "
                        "interaction's, the right)")
    e.add_argument("--interest-a", default=None, help="interest bones of A only")
    e.add_argument("--interest-b", default=None, help="interest bones of B only")
    e.add_argument("--palm-bone", default=None, help="bone of the palm (default: last interest "
                   "bone)")
    e.add_argument("--palm-normal", default=None,
                   help="palm normal in the palm bone's frame, x,y,z (e.g. 0,0.978,-0.208 for "
                        "data_synth's right hand); default: none")
    e.add_argument("--lateral", default="auto",
                   help='side of a 0 face that touches: "auto" (the palm where its normal is '
                        'known, else towards the partner), "palm", or x,y,z (default: auto)')


def _parser() -> argparse.ArgumentParser:
    from mhvlib.editing.result import FACING, PHYSICAL_CLEARANCE_ITER
    from mhvlib.templates import TEMPLATES

    interactions = [name.replace(" ", "-") for name in TEMPLATES]
    p = argparse.ArgumentParser(prog="mhv", description=__doc__.split("\n\n")[0])
    p.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("reproduce", help="reproduce the paper's experiments (docs/method.md §6)")
    r.add_argument("experiment", choices=[*EXPERIMENTS, "all", *REAL, *BEYOND, *GROUP_SCENES],
                   help="the paper's experiments (all = both), real motion capture, a "
                        "synthetic interaction beyond the paper (hand-on-shoulder), or a "
                        "scene of more hands or people (docs/method.md §5.7)")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--overwrite", action="store_true", help="replace existing results")
    r.add_argument("--resolution", type=float, default=None,
                   help="marching-cubes cells per stature (default: 150; 60 for CMU takes)")
    r.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    r.add_argument("--no-gif", action="store_true", help="skip the animated GIF")
    r.add_argument("--strict", action="store_true",
                   help="exit with status 1 when the verdict is not good")
    r.add_argument("--separately", action="store_true",
                   help="real takes: move, turn and time-warp B first (issue 6, experiment 2)")
    r.set_defaults(func=_cmd_reproduce)
    e = sub.add_parser("edit", help="edit two takes into contact (docs/method.md §5)")
    _take_arguments(e)
    what = e.add_argument_group("what to edit (one of)")
    what.add_argument("--interaction", default=None, choices=interactions,
                      help="find the plan for this interaction from the takes' own motion "
                           "(docs/method.md §7.2)")
    what.add_argument("--plan", default=None, help="a plan JSON written by `mhv plan`")
    what.add_argument("--commands", default=None,
                      help='one command per segment, e.g. "C0,0;C0,0" (with --disc-counts)')
    e.add_argument("--disc-counts", "--frames", dest="disc_counts", default=None,
                   help="N_i per segment, e.g. 13,11 (--frames is the older name)")
    e.add_argument("--tempo", default="a", choices=("a", "b", "mean"),
                   help="with --interaction: whose tempo sets N_i (default: a)")
    e.add_argument("--out", required=True, help="output folder")
    e.add_argument("--overwrite", action="store_true", help="replace an existing result")
    e.add_argument("--segments-a", default=None, help="segment boundary frames of A, e.g. 11")
    e.add_argument("--segments-b", default=None, help="segment boundary frames of B")
    e.add_argument("--skip-posture", action="store_true", help="skip posture editing")
    e.add_argument("--clearance", type=int, default=PHYSICAL_CLEARANCE_ITER, metavar="ROUNDS",
                   help="rounds per frame that move a hand out of the other body "
                        f"(docs/method.md §5.5; default: {PHYSICAL_CLEARANCE_ITER}, 0: off)")
    e.add_argument("--facing", type=float, default=0.0, metavar="WEIGHT",
                   help="weight that turns the touching surfaces to face each other, e.g. "
                        f"{FACING:g} (docs/method.md §5.6; default: 0, off)")
    e.add_argument("--strict", action="store_true",
                   help="exit with status 1 when the verdict is not good")
    e.add_argument("--threshold", action="append", default=None, metavar="NAME=VALUE",
                   help="a verdict threshold, e.g. penetration_mm=3 (repeatable; default: "
                        "mhvlib.verdict.Thresholds)")
    e.add_argument("--no-gif", action="store_true", help="skip the animated GIF")
    e.set_defaults(func=_cmd_edit)
    n = sub.add_parser("plan", help="find the phases, commands and N_i of two takes of one "
                       "interaction (docs/method.md §7.2)")
    _take_arguments(n, resolution=20.0)
    n.add_argument("--interaction", required=True, choices=interactions,
                   help="the interaction template (mhvlib.templates)")
    n.add_argument("--tempo", default="a", choices=("a", "b", "mean"),
                   help="whose tempo sets N_i (default: a)")
    n.add_argument("--out", default=None, help="write the plan to this JSON file")
    n.set_defaults(func=_cmd_plan)
    m = sub.add_parser("import", help="dress a BVH take into a 3D video folder")
    m.add_argument("take", help="a .bvh file")
    m.add_argument("--out", required=True, help="output folder")
    m.add_argument("--overwrite", action="store_true", help="replace an existing folder")
    m.add_argument("--fps", type=float, default=None,
                   help="resample to this frame rate (default: the take's own)")
    m.add_argument("--frames", default=None, help="frames to keep, A:B (B exclusive)")
    m.add_argument("--resolution", type=float, default=60.0,
                   help="cells per stature of the dressed body (default: 60)")
    m.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    _dress_argument(m)
    m.set_defaults(func=_cmd_import)
    i = sub.add_parser("info", help="summarise a saved video folder or a BVH take")
    i.add_argument("folder", help="a video folder or a .bvh file")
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
