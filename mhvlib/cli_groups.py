"""``mhv reproduce`` of the group scenes (docs/method.md §5.7): more hands, more people.

``mhv reproduce hands-on-shoulders|two-handed-handshake|two-handed-reach|
high-five-and-shoulder|three-way-high-five|shoulder-rub|cmu-shoulder-rub --out DIR`` edits one
scene of :mod:`data_synth.groups` with :func:`mhvlib.editing.group.edit_group` and writes into
``DIR/<scene>/``: ``input_a/``, ``input_b/`` ... and ``edited_a/`` ... (docs/format.md),
``report.json`` (:func:`~mhvlib.editing.group.group_report`, a verdict per contact, and
for the shoulder rubs their facts: :func:`data_synth.groups.rub_report`),
``comparison_strip.png`` (as captured above the edit), ``contacts.png`` (every contact's
surface gap and penetration), ``edited.glb`` and, unless ``--no-gif``, ``edited.gif`` /
``edited.mp4``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from mhvlib.errors import MHVError

__all__ = ["GROUP_SCENES", "reproduce_group"]

GROUP_SCENES = {"hands-on-shoulders": "hands_on_shoulders",
                "two-handed-handshake": "two_handed_handshake",
                "two-handed-reach": "two_handed_reach",
                "high-five-and-shoulder": "high_five_and_shoulder",
                "three-way-high-five": "three_way_high_five",
                "shoulder-rub": "shoulder_rub",
                "cmu-shoulder-rub": "cmu_shoulder_rub"}
"""The group scenes by command-line name (not part of ``all``, the paper's two)."""


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def reproduce_group(key: str, out: Path, overwrite: bool, resolution: float | None, seed: int,
                    gif: bool, separately: bool = False) -> dict:
    """Edit the group scene ``key`` and write its folder; returns its report."""
    from data_synth import groups  # the command line (cli, cli_groups) alone reaches data_synth
    from data_synth.scenarios import Separately
    from mhvlib.editing.group import group_report, group_verdicts
    from mhvlib.io import atomic_folder

    t0 = time.perf_counter()
    name = GROUP_SCENES[key]
    kwargs = {"seed": seed} if resolution is None else {"seed": seed, "resolution": resolution}
    if separately:
        if not name.startswith("cmu_"):
            raise MHVError("--separately applies to real takes (cmu-shoulder-rub): the "
                           "synthetic scenes are captured separately already")
        kwargs["separately"] = Separately(seed=seed)
    _progress(f"[{key}] capturing the performers (resolution {resolution or 'default'}) ...")
    sc = groups.GROUPS[name](**kwargs)
    t_capture = time.perf_counter() - t0
    result = sc.edit(progress=lambda m: _progress(f"[{key}] {m}"))
    _progress(f"[{key}] measuring every contact on the final videos")
    t = time.perf_counter()
    rep = groups.rub_report(result, **groups.RUBS[name]) if name in groups.RUBS else {
        "group": group_report(result)}
    verdicts = [v.as_dict() for v in group_verdicts(result, rep["group"])]
    report = {"experiment": sc.name, "description": sc.description, **rep,
              "verdicts": verdicts, "passed": all(v["passed"] for v in verdicts),
              "inputs": [{"name": v.name, "frames": len(v), "fps": v.fps,
                          "height_m": round(float(np.ptp(v.frames[0].vertices[:, 2])), 4)}
                         for v in sc.videos],
              "seed": seed, "resolution": resolution}
    report["runtime_s"] = {**rep["group"]["runtime_s"], "capture": round(t_capture, 3),
                           "metrics": round(time.perf_counter() - t, 3)}
    folder = out / (f"{key}-separately" if separately else key)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        _write(tmp, sc, result, report, key, gif)
    _summary(key, report)
    _progress(f"[{key}] done in {time.perf_counter() - t0:.1f} s -> {folder}")
    return report


def _write(tmp: Path, sc, result, report: dict, key: str, gif: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mhvlib.io import save_video, write_glb, write_text_atomic
    from mhvlib.viz import (
        group_masks,
        group_strip,
        plot_group_contacts,
        render_animation,
        save_gif,
        save_image,
        save_mp4,
    )

    letters = "abcdefghijklmnopqrstuvwxyz"
    _progress(f"[{key}] saving {len(sc.videos)} inputs and the edit "
              f"({result.n_output_frames} frames)")
    for k, (v, e) in enumerate(zip(sc.videos, result.videos)):
        save_video(v, tmp / f"input_{letters[k]}")
        save_video(e, tmp / f"edited_{letters[k]}")
    _progress(f"[{key}] rendering the strip and the contacts' plot")
    save_image(group_strip(result, n=5), tmp / "comparison_strip.png")
    fig = plot_group_contacts(report["group"])
    fig.savefig(tmp / "contacts.png", dpi=110)
    plt.close(fig)
    write_glb(tmp / "edited.glb", list(result.videos))
    if gif:
        _progress(f"[{key}] rendering edited.gif and edited.mp4")
        images = render_animation(list(result.videos), highlight=group_masks(result))
        save_gif(list(result.videos), tmp / "edited.gif", images=images)
        save_mp4(images, tmp / "edited.mp4", result.videos[0].fps)
    write_text_atomic(tmp / "report.json", json.dumps(report, indent=2))


def _summary(key: str, report: dict) -> None:
    for c, v in zip(report["group"]["contacts"], report["verdicts"]):
        _progress(f"[{key}] contact {c['contact']} (performers {c['performers'][0]} and "
                  f"{c['performers'][1]}, {' / '.join(c['roles'])}): surface gap "
                  f"{c['max_surface_gap_mm']:.2f} mm, penetration {c['max_penetration_mm']:.2f} "
                  f"mm; verdict {'good' if v['passed'] else 'NOT GOOD'}")
        for check in v["checks"]:
            if not check["passed"]:
                _progress(f"[{key}]   FAIL  {check['name']}: {check['value']:.4g} "
                          f"{check['unit']} (at most {check['threshold']:g})")
    pairs = ", ".join(f"{k}: {x:.2f} mm"
                      for k, x in report["group"]["pairs_penetration_mm"].items())
    _progress(f"[{key}] deepest penetration between every two performers: {pairs}")
    for hand, h in report.get("hands", {}).items():
        on = ", ".join(f"{bone} {share:.0%}" for bone, share in h.get("touching", {}).items())
        _progress(f"[{key}] {hand} hand over the rubbing: surface gap "
                  f"{h['max_surface_gap_mm']:.2f} mm, period {h['period_edited_s']:.3f} s "
                  f"(captured {h['period_captured_s']:.3f} s); on B's {on or 'nothing'}")
