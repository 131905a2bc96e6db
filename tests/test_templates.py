"""Interaction templates (mhvlib.templates): phases to commands, a user's own, consistency."""

import json

import pytest

from mhvlib.errors import ParameterError
from mhvlib.templates import TEMPLATES, Template, template
from mhvlib.verdict import boundary_warnings


def test_the_vocabulary_covers_the_common_contacts():
    assert {"handshake", "high five", "low five", "fist bump", "push", "punch",
            "hand on shoulder"} <= set(TEMPLATES)
    assert [str(c) for c in template("high-five").commands([1, 0])] == ["C+,+"]
    assert template("Hand_on_shoulder").parts == ("right hand", "left shoulder")


@pytest.mark.parametrize("name", sorted(TEMPLATES))
def test_every_template_can_touch_at_every_shared_frame(name):
    t = TEMPLATES[name]
    cmds = t.commands([2 if p.command.is_continuous else 1 for p in t.phases])  # every phase
    assert boundary_warnings(cmds) == (), name


def test_a_users_own_interaction_round_trips_through_json():
    mine = {"name": "hand slap", "parts": ["left hand", "right hand"], "contact": "slap",
            "phases": [{"name": "swing", "command": "C+,0"},
                       {"name": "after", "command": "C0,-", "optional": True}]}
    t = Template.from_dict(json.loads(json.dumps(mine)))
    assert Template.from_dict(t.as_dict()) == t
    assert [str(c) for c in t.commands({"swing": 1})] == ["C+,0"]


def test_bad_templates_and_counts_are_refused():
    with pytest.raises(ParameterError, match="no interaction template"):
        template("waltz")
    with pytest.raises(ParameterError, match="needs at least one segment"):
        template("handshake").commands({"reach": 1, "shake": 0})
    with pytest.raises(ParameterError, match="no phase"):
        template("handshake").commands({"grip": 1})
    with pytest.raises(ParameterError, match="instantaneous.*one segment, not 2"):
        template("handshake").commands([2, 1, 1])
    with pytest.raises(ParameterError, match="3 phases, 2 piece counts"):
        template("handshake").commands([1, 1])
    with pytest.raises(ParameterError, match="repeats a phase"):
        Template("x", (("a", "C0,0"), ("a", "C0,0")))
    with pytest.raises(ParameterError, match="needs a name and phases"):
        Template.from_dict({"phases": [{"name": "a"}]})
