"""ipywidgets helpers for the notebooks; the logic is plain functions tested without a browser."""

from __future__ import annotations

from mhvlib.contact import TABLE1, Command, Face

__all__ = ["command_text", "contact_picker"]


def command_text(face_a: str | Face, face_b: str | Face) -> str:
    """What the picker shows for a pair of faces: the command, its kind, table 1's meaning.

    Examples
    --------
    >>> command_text("0", "0")
    'C0,0 · continuous · side faces touch: the hands move together (handshake (shaking))'
    """
    cmd = Command(Face.parse(face_a), Face.parse(face_b))
    for row in TABLE1:
        if row.command == cmd:
            return f"{cmd} · {cmd.kind} · {row.meaning} ({', '.join(row.examples)})"
    mirror = Command(cmd.b, cmd.a)
    for row in TABLE1:
        if row.command == mirror:
            return f"{cmd} · {cmd.kind} · table 1's {mirror} with A and B swapped"
    return f"{cmd} · {cmd.kind}"


def contact_picker():
    """Two dropdowns (A's face, B's face) and the resulting command, as an ipywidgets box."""
    import ipywidgets as w

    faces = [("+ (leading)", "+"), ("− (trailing)", "-"), ("0 (side)", "0")]
    a = w.Dropdown(options=faces, value="0", description="A's face")
    b = w.Dropdown(options=faces, value="0", description="B's face")
    out = w.HTML(command_text(a.value, b.value))

    def update(_change=None) -> None:
        out.value = command_text(a.value, b.value)

    a.observe(update, names="value")
    b.observe(update, names="value")
    return w.VBox([w.HBox([a, b]), out])
