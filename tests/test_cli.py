import json

import numpy as np
import pytest

from mhvlib.cli import main

OUTPUTS = ["bones_a.png", "bones_b.png", "comparison_strip.png", "contact_gap.png",
           "disc_positions.png", "edited.gif", "edited.glb", "edited.mp4", "edited_a", "edited_b",
           "input_a", "input_b",
           "report.json", "simultaneous_strip.png"]


def test_reproduce_writes_videos_figures_and_report(tmp_path, capsys):
    assert main(["reproduce", "high-five", "--out", str(tmp_path), "--resolution", "45"]) == 0
    out = tmp_path / "high-five"
    assert sorted(p.name for p in out.iterdir()) == OUTPUTS
    report = json.loads((out / "report.json").read_text())
    assert report["commands"] == ["C+,+"] and report["frames_per_segment"] == [8]
    assert report["total_frames"] == 8 and report["contact_frames"] == [7]
    assert report["inputs"]["a"]["frames"] == 8 and report["inputs"]["b"]["frames"] == 13
    assert report["after"]["max_contact_gap_mm"] <= 5.0
    assert report["simultaneous"]["max_contact_gap_mm"] >= 50.0
    assert report["duration_matched"]["max_contact_gap_mm"] >= 50.0
    assert report["segments"][0]["posture"]["skipped"]  # as in the paper (docs/method.md §6)
    for key in ("position", "posture", "motion", "surface", "total"):
        assert report["runtime_s"][key] >= 0
    assert (out / "comparison_strip.png").stat().st_size > 10_000
    assert (out / "edited.gif").read_bytes()[:6] == b"GIF89a"
    assert (out / "edited.glb").read_bytes()[:4] == b"glTF"
    assert (out / "edited.mp4").read_bytes()[4:8] == b"ftyp"
    assert not list(tmp_path.glob(".*"))  # no temporary folder left behind
    assert "done" in capsys.readouterr().err
    # a second run refuses to overwrite, with one line and status 2
    assert main(["reproduce", "high-five", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--overwrite" in err[0]


def test_edit_two_saved_videos(tmp_path, capsys, high_five_low):
    from mhvlib.io import load_video, save_video

    save_video(high_five_low.a, tmp_path / "a")
    save_video(high_five_low.b, tmp_path / "b")
    args = ["edit", str(tmp_path / "a"), str(tmp_path / "b"), "--commands", "C+,+",
            "--frames", "10", "--out", str(tmp_path / "out"), "--no-gif", "--skip-posture"]
    assert main(args) == 0
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["total_frames"] == 10 and report["after"]["max_contact_gap_mm"] <= 5.0
    assert len(load_video(tmp_path / "out" / "edited_a")) == 10
    # the physical defaults (clearance on, facing off) reach the edit, and the options change them
    assert report["params"] == {"skip_posture": True, "clearance_iter": 12, "facing": 0.0}
    assert main(args + ["--overwrite", "--clearance", "0", "--facing", "10"]) == 0
    report2 = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report2["params"] == {"skip_posture": True, "clearance_iter": 0, "facing": 10.0}
    # the verdict is in the report and printed; --strict exits 1 on a bad one
    v = report["verdict"]
    assert [c["name"] for c in v["checks"]][:3] == ["contact gap", "surface gap", "penetration"]
    assert "verdict:" in capsys.readouterr().err
    loose = ["--threshold", "penetration_mm=1000", "--threshold", "surface_gap_mm=1000"]
    assert main(args + ["--strict", "--overwrite", *loose]) == 0
    tight = main(args + ["--strict", "--overwrite", *loose, "--threshold", "joint_change_deg=0"])
    assert tight == 1  # a joint moved: no edit changes nothing
    assert "FAIL  joint change" in capsys.readouterr().err
    assert main(args + ["--overwrite", "--threshold", "speed=3"]) == 2
    assert "--threshold speed" in capsys.readouterr().err
    # N outside [8, 13]: one line naming the range, status 2, nothing written
    bad = args[:6] + ["20", "--out", str(tmp_path / "bad"), "--no-gif"]
    assert main(bad) == 2
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if line.startswith("mhv: error")]
    assert len(errors) == 1 and "[8, 13]" in errors[0] and "Traceback" not in err
    assert not (tmp_path / "bad").exists()
    assert main(args[:4] + ["C7,7"] + args[5:7] + ["--out", str(tmp_path / "bad")]) == 2
    assert "unknown" in capsys.readouterr().err


def test_info_and_user_errors(tmp_path, capsys, high_five_low):
    from mhvlib.io import save_video

    save_video(high_five_low.a, tmp_path / "a")
    assert main(["info", str(tmp_path / "a")]) == 0
    assert "8 frames" in capsys.readouterr().out
    assert main(["info", str(tmp_path / "nothing")]) == 2
    assert "not a folder" in capsys.readouterr().err
    with pytest.raises(Exception, match="not a folder"):
        main(["--debug", "info", str(tmp_path / "nothing")])


def test_an_interrupted_edit_leaves_nothing_and_keeps_the_old_result(tmp_path, capsys,
                                                                     high_five_low, monkeypatch):
    import mhvlib.viz
    from mhvlib.io import save_video

    save_video(high_five_low.a, tmp_path / "a")
    save_video(high_five_low.b, tmp_path / "b")
    out = tmp_path / "out"
    args = ["edit", str(tmp_path / "a"), str(tmp_path / "b"), "--commands", "C+,+",
            "--frames", "8", "--out", str(out), "--skip-posture"]

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt  # as a user pressing Ctrl-C while the GIF renders

    monkeypatch.setattr(mhvlib.viz, "save_gif", interrupted)
    with pytest.raises(KeyboardInterrupt):
        main(args)
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["a", "b"]
    # an existing result survives an interrupted --overwrite
    monkeypatch.undo()
    assert main(args + ["--no-gif"]) == 0
    before = (out / "report.json").read_bytes()
    monkeypatch.setattr(mhvlib.viz, "save_gif", interrupted)
    with pytest.raises(KeyboardInterrupt):
        main(args + ["--overwrite"])
    assert (out / "report.json").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "b", "out"]
    capsys.readouterr()


def test_reproduce_a_real_take_separately(tmp_path, capsys):
    args = ["reproduce", "cmu-high-five", "--out", str(tmp_path), "--resolution", "35",
            "--no-gif", "--separately"]
    assert main(args) == 0
    report = json.loads((tmp_path / "cmu-high-five-separately" / "report.json").read_text())
    assert report["after"]["max_surface_gap_mm"] <= 5
    assert "separately" in report["description"]
    capsys.readouterr()
    assert main(["reproduce", "handshake", "--out", str(tmp_path), "--separately"]) == 2
    assert "real takes" in capsys.readouterr().err


def test_reproduce_an_interaction_beyond_the_paper(tmp_path, capsys):
    """mhv reproduce hand-on-shoulder: edited as plans edit (clearance on), not part of all."""
    args = ["reproduce", "hand-on-shoulder", "--out", str(tmp_path), "--resolution", "45",
            "--no-gif"]
    assert main(args) == 0
    report = json.loads((tmp_path / "hand-on-shoulder" / "report.json").read_text())
    assert report["commands"] == ["C+,0"] and report["total_frames"] == 8
    assert report["params"]["clearance_iter"] == 12
    assert report["after"]["max_surface_gap_mm"] <= 5
    assert "hand-on-shoulder" in capsys.readouterr().err


def test_reproduce_a_scene_of_three_performers(tmp_path, capsys):
    """mhv reproduce three-way-high-five: every performer's input and edit, a verdict per
    contact, the strip and the contacts' plot; --separately is for real takes only."""
    from mhvlib.io import load_video

    args = ["reproduce", "three-way-high-five", "--out", str(tmp_path), "--resolution", "45",
            "--no-gif"]
    assert main(args) == 0
    folder = tmp_path / "three-way-high-five"
    report = json.loads((folder / "report.json").read_text())
    assert len(report["verdicts"]) == 2 and len(report["inputs"]) == 3
    assert [c["roles"] for c in report["group"]["contacts"]] == [["edit", "edit"],
                                                                  ["edit", "kept"]]
    for c in report["group"]["contacts"]:
        assert c["max_surface_gap_mm"] <= 5
    assert max(report["group"]["pairs_penetration_mm"].values()) <= 5
    lengths = {len(load_video(folder / f"edited_{k}")) for k in "abc"}
    assert lengths == {report["group"]["total_frames"]}
    for name in ("comparison_strip.png", "contacts.png", "edited.glb"):
        assert (folder / name).stat().st_size > 1000
    assert "deepest penetration between every two performers" in capsys.readouterr().err
    assert main(["reproduce", "three-way-high-five", "--out", str(tmp_path),
                 "--separately"]) == 2
    assert "real takes" in capsys.readouterr().err


def test_bvh_takes_import_inform_and_edit(tmp_path, capsys, high_five_low):
    """A BVH take is dressed into a video folder, summarised, and edited directly."""
    from mhvlib.io import load_video, write_bvh

    paths = []
    for name, v in (("a", high_five_low.a), ("b", high_five_low.b)):
        path = tmp_path / f"{name}.bvh"
        write_bvh(path, v.skeleton, v.root_translations, v.rotations, v.fps, scale=0.01)
        paths.append(str(path))
    assert main(["info", paths[1]]) == 0
    out = capsys.readouterr().out
    assert "13 frames at 10 fps" in out and "assumed scale: cm" in out and "up y" in out
    assert main(["import", paths[1], "--out", str(tmp_path / "vb"), "--frames", "2:11",
                 "--resolution", "35"]) == 0
    vb = load_video(tmp_path / "vb")
    assert len(vb) == 9 and vb.fps == 10
    np.testing.assert_allclose(vb.rotations, high_five_low.b.rotations[2:11], atol=1e-6)
    assert main(["import", paths[1], "--out", str(tmp_path / "vb30"), "--fps", "30",
                 "--resolution", "35"]) == 0
    assert len(load_video(tmp_path / "vb30")) == 37  # 12 steps of 1/10 s at 30 fps, + 1
    assert main(["import", paths[1], "--out", str(tmp_path / "vr"), "--frames", "2:11",
                 "--resolution", "35", "--dress", "rigged"]) == 0  # one mesh, lazy frames
    vr = load_video(tmp_path / "vr")
    assert len(vr) == 9 and all(f.lazy and f.faces is vr.frames[0].faces for f in vr.frames)
    assert not list((tmp_path / "vr" / "frames").iterdir())  # saved as recipes
    capsys.readouterr()
    assert main(["info", str(tmp_path / "vr")]) == 0
    assert "9 of them skinned from 1 mesh when read" in capsys.readouterr().out
    np.testing.assert_allclose(vr.rotations, vb.rotations, atol=1e-12)
    assert main(["import", paths[1], "--out", str(tmp_path / "bad"), "--frames", "9:3"]) == 2
    assert "--frames '9:3' is not a range" in capsys.readouterr().err
    args = ["edit", paths[0], paths[1], "--commands", "C+,+", "--disc-counts", "8", "--fps",
            "10", "--resolution", "35", "--out", str(tmp_path / "edit"), "--no-gif",
            "--skip-posture"]
    assert main(args) == 0
    report = json.loads((tmp_path / "edit" / "report.json").read_text())
    assert report["total_frames"] == 8 and report["after"]["max_contact_gap_mm"] <= 10.0
    assert main([*args[:-3], str(tmp_path / "edit_rigged"), "--no-gif", "--skip-posture",
                 "--dress", "rigged"]) == 0
    rigged = json.loads((tmp_path / "edit_rigged" / "report.json").read_text())
    assert rigged["total_frames"] == 8 and rigged["after"]["max_contact_gap_mm"] <= 10.0
    assert all(f.lazy for f in load_video(tmp_path / "edit_rigged" / "edited_a").frames)
    capsys.readouterr()
    # errors name the command's flags, not the library's parameters
    assert main(args[:4] + ["C+,+;C0,0", "--disc-counts", "8,5"] + args[7:-4]
                + ["--out", str(tmp_path / "bad2")]) == 2
    err = capsys.readouterr().err
    assert "--segments-a" in err and "segments_a" not in err


CMU_DIR = __import__("pathlib").Path(__file__).resolve().parents[1] / "data" / "cmu"


def test_plan_then_edit_real_takes_with_nothing_but_the_interaction(tmp_path, capsys):
    """Issue 13: `mhv plan` finds the phases of two BVH takes; `mhv edit --plan` and
    `--interaction` edit them; the plan is saved next to the result."""
    a, b = str(CMU_DIR / "20_11.bvh"), str(CMU_DIR / "21_11.bvh")
    plan_path = tmp_path / "plan.json"
    assert main(["plan", a, b, "--interaction", "high-five", "--out", str(plan_path)]) == 0
    err = capsys.readouterr().err
    assert "assumed first frame: a calibration pose, dropped" in err
    assert "reach" in err and "C+,+" in err
    plan = json.loads(plan_path.read_text())
    assert [s["phase"] for s in plan["steps"]] == ["reach", "withdraw"]
    assert plan["fps"] == 30.0 and plan["interaction"]["name"] == "high five"
    # keep the reach only (a user's change of the plan), then edit by it
    plan["steps"] = plan["steps"][:1]
    plan_path.write_text(json.dumps(plan))
    out = tmp_path / "out"
    assert main(["edit", a, b, "--plan", str(plan_path), "--out", str(out), "--no-gif",
                 "--resolution", "30"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["commands"] == ["C+,+"] and report["after"]["max_contact_gap_mm"] <= 5
    assert json.loads((out / "plan.json").read_text())["steps"] == plan["steps"]
    assert "verdict:" in capsys.readouterr().err
    # --interaction alone finds the plan itself
    assert main(["edit", a, b, "--interaction", "high-five", "--out", str(tmp_path / "o2"),
                 "--no-gif", "--resolution", "30"]) == 0
    saved = json.loads((tmp_path / "o2" / "plan.json").read_text())
    assert [s["phase"] for s in saved["steps"]] == ["reach", "withdraw"]
    capsys.readouterr()


def test_edit_needs_one_way_to_say_what_to_edit(tmp_path, capsys):
    a, b = str(CMU_DIR / "20_11.bvh"), str(CMU_DIR / "21_11.bvh")
    assert main(["edit", a, b, "--out", str(tmp_path / "x")]) == 2
    assert "one of --interaction" in capsys.readouterr().err
    assert main(["edit", a, b, "--interaction", "handshake", "--plan", "p.json",
                 "--out", str(tmp_path / "x")]) == 2
    assert "--interaction, --plan" in capsys.readouterr().err
    assert main(["edit", a, b, "--commands", "C+,+", "--out", str(tmp_path / "x")]) == 2
    assert "--commands needs --disc-counts" in capsys.readouterr().err
    assert main(["edit", a, b, "--interaction", "handshake", "--disc-counts", "9",
                 "--out", str(tmp_path / "x")]) == 2
    assert "go with --commands" in capsys.readouterr().err
    assert main(["edit", a, b, "--plan", str(tmp_path / "none.json"),
                 "--out", str(tmp_path / "x")]) == 2
    assert "no such plan" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_plan_two_saved_video_folders(tmp_path, capsys, handshake_low):
    """`mhv plan` reads video folders too and finds the paper's handshake segments."""
    from mhvlib.io import save_video

    save_video(handshake_low.a, tmp_path / "a")
    save_video(handshake_low.b, tmp_path / "b")
    out = tmp_path / "plan.json"
    assert main(["plan", str(tmp_path / "a"), str(tmp_path / "b"), "--interaction", "handshake",
                 "--out", str(out), "--palm-normal", "0,0.978,-0.208",
                 "--interest", "r_elbow,r_wrist"]) == 0
    plan = json.loads(out.read_text())
    assert [s["command"] for s in plan["steps"]] == ["C0,0", "C0,0"]
    assert [s["segments"] for s in plan["steps"]] == [[[0, 11], [0, 15]], [[11, 21], [15, 26]]]
    assert plan["lateral"] == ["palm", "palm"]
    assert "merged" not in capsys.readouterr().err


def test_plan_with_the_other_hand_says_it_never_rises(tmp_path, capsys):
    a, b = str(CMU_DIR / "18_01.bvh"), str(CMU_DIR / "19_01.bvh")
    assert main(["plan", a, b, "--interaction", "handshake", "--hand", "left"]) == 2
    err = capsys.readouterr().err
    assert "rises only" in err and "--hand" in err and "Traceback" not in err
