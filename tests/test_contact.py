import numpy as np
import pytest
from helpers import INTEREST, line, moving_hand

from mhvlib.contact import TABLE1, Command, Face, Kind, suggest_command
from mhvlib.errors import ParameterError
from mhvlib.mhv import build_mhvs
from mhvlib.segmentation import segment_video

ALL = {"C+,−": (Kind.CONTINUOUS, [0, 1, 2, 3, 4]), "C0,0": (Kind.CONTINUOUS, [0, 1, 2, 3, 4]),
       "C+,+": (Kind.INSTANTANEOUS, [4]), "C−,−": (Kind.INSTANTANEOUS, [0]),
       "C+,0": (Kind.INSTANTANEOUS, [4]), "C0,−": (Kind.INSTANTANEOUS, [0])}


@pytest.mark.parametrize("text", list(ALL))
def test_commands_parse_print_and_classify(text):
    c = Command.parse(text)
    assert str(c) == text
    assert Command.parse(text.replace("−", "-")) == c
    kind, frames = ALL[text]
    assert c.kind is kind
    assert c.contact_frames(5).tolist() == frames


def test_table1_lists_the_six_commands():
    assert [str(r.command) for r in TABLE1] == ["C+,−", "C0,0", "C+,+", "C−,−", "C+,0", "C0,−"]
    assert all(r.examples for r in TABLE1)


def test_bad_commands():
    for bad in ("C+", "X0,0", "C*,0", "", "C0;0"):
        with pytest.raises(ParameterError):
            Command.parse(bad)
    with pytest.raises(ParameterError):
        Face.parse("x")


def test_start_end_usage():
    assert Command.parse("C+,+").uses_end and not Command.parse("C+,+").uses_start
    assert Command.parse("C-,-").uses_start and not Command.parse("C-,-").uses_end
    assert Command.parse("C0,0").uses_start and Command.parse("C0,0").uses_end


# B stands 1 m in front of A (along +x) facing A; the hands move as each command says
EXAMPLES = {
    "C+,−": (([0.3, 0, 1.2], [0.5, 0, 1.2]), ([0.55, 0, 1.2], [0.75, 0, 1.2])),  # push / yield
    "C0,0": (([0.4, 0, 1.0], [0.4, 0, 1.2]), ([0.6, 0.05, 1.0], [0.6, 0.05, 1.2])),  # shake
    "C+,+": (([0.2, 0, 1.2], [0.45, 0, 1.5]), ([0.8, 0, 1.2], [0.55, 0, 1.5])),  # high five
    "C−,−": (([0.45, 0, 1.2], [0.2, 0, 1.0]), ([0.55, 0, 1.2], [0.8, 0, 1.0])),  # drop
    "C+,0": (([0.2, 0, 1.3], [0.5, 0, 1.3]), ([0.55, -0.2, 1.3], [0.55, 0.1, 1.3])),  # punch
    "C0,−": (([0.5, -0.1, 1.3], [0.5, 0.1, 1.1]), ([0.55, 0, 1.3], [0.8, 0, 1.3])),  # after
}


@pytest.mark.parametrize("text", list(EXAMPLES))
def test_suggest_command_on_synthetic_examples(text):
    (a0, a1), (b0, b1) = EXAMPLES[text]
    va = moving_hand(line(a0, a1, 7), root=(0, 0, 0))
    vb = moving_hand(line(b0, b1, 9), root=(1.0, 0, 0))
    ma = build_mhvs(va, INTEREST, segment_video(va, INTEREST))
    mb = build_mhvs(vb, INTEREST, segment_video(vb, INTEREST))
    s = suggest_command(ma[0], mb[0])
    assert str(s.command) == text and s.score > 0


@pytest.mark.parametrize("name", ["handshake", "high_five"])
def test_suggest_command_recovers_the_scenarios(name, handshake_low, high_five_low):
    sc = {"handshake": handshake_low, "high_five": high_five_low}[name]
    ma = build_mhvs(sc.a, sc.interests[0], segment_video(sc.a, sc.interests[0]))
    mb = build_mhvs(sc.b, sc.interests[1], segment_video(sc.b, sc.interests[1]))
    got = [str(suggest_command(a, b).command) for a, b in zip(ma, mb)]
    assert got == [str(Command.parse(c)) for c in sc.commands]


@pytest.mark.parametrize("name", ["push", "punch", "dap"])
def test_suggest_command_recovers_the_other_scenarios(name):
    from data_synth import scenarios

    sc = scenarios.SCENARIOS[name](resolution=30)
    ma = build_mhvs(sc.a, sc.interests[0], segment_video(sc.a, sc.interests[0]))
    mb = build_mhvs(sc.b, sc.interests[1], segment_video(sc.b, sc.interests[1]))
    got = [str(suggest_command(a, b).command) for a, b in zip(ma, mb)]
    assert got == [str(Command.parse(c)) for c in sc.commands]


def test_suggest_needs_a_direction_when_both_stand_at_one_place():
    va = moving_hand(line([0.3, 0, 1], [0.3, 0, 1.2], 5))
    m = build_mhvs(va, INTEREST, segment_video(va, INTEREST))[0]
    with pytest.raises(ParameterError, match="towards"):
        suggest_command(m, m)
    assert str(suggest_command(m, m, towards=np.array([1.0, 0, 0])).command) == "C0,0"
