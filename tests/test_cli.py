import json

import pytest

from mhvlib.cli import main


def test_reproduce_writes_inputs_strips_and_report(tmp_path, capsys):
    assert main(["reproduce", "high-five", "--out", str(tmp_path), "--resolution", "35"]) == 0
    out = tmp_path / "high-five"
    names = sorted(p.name for p in out.iterdir())
    assert names == ["bones_a.png", "bones_b.png", "input_a", "input_b", "report.json",
                     "simultaneous_strip.png"]
    report = json.loads((out / "report.json").read_text())
    assert report["commands"] == ["C+,+"] and report["frames_per_segment"] == [8]
    assert report["inputs"]["a"]["frames"] == 8 and report["inputs"]["b"]["frames"] == 13
    assert (out / "simultaneous_strip.png").stat().st_size > 10_000
    assert "done" in capsys.readouterr().err
    # a second run refuses to overwrite, with one line and status 2
    assert main(["reproduce", "high-five", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--overwrite" in err[0]


def test_info_and_user_errors(tmp_path, capsys, high_five_low):
    from mhvlib.io import save_video

    save_video(high_five_low.a, tmp_path / "a")
    assert main(["info", str(tmp_path / "a")]) == 0
    assert "8 frames" in capsys.readouterr().out
    assert main(["info", str(tmp_path / "nothing")]) == 2
    assert "not a folder" in capsys.readouterr().err
    with pytest.raises(Exception, match="not a folder"):
        main(["--debug", "info", str(tmp_path / "nothing")])
