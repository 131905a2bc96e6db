"""Several contacts, several hands, several people: :func:`edit_group` (docs/method.md §5.7).

The paper edits one contact between two performers.  A group edit is a list
of performers and a list of contacts between any two of their parts, with one
timeline for all.  It is edited one contact at a time, each later contact
fitted to what the earlier ones made:

1. the first contact is the paper's edit of two performers
   (:class:`~mhvlib.editing.pipeline.Editor`); its output segments are the
   timeline;
2. a contact that brings in a new performer keeps the partner already edited
   as it is (role ``"kept"``) and fits the newcomer to it: position editing
   places the newcomer, posture and motion editing pose and time it onto the
   partner's timeline (each ``N_i`` is the partner's own count), surface
   generation gives it meshes;
3. a contact between two performers already edited (a second hand) keeps one
   end (the part an earlier contact used, else a part that stays, else the
   second end) and edits the other (role ``"timed"``): no position editing, no
   time warp; its new part's chain and its torso are posed together with its
   earlier contacts, which are held where they are (the step's performer carries
   its earlier parts after the new one, :mod:`mhvlib.editing.hold`).

So every contact is made by the edit that saw it last, and later ones do not
undo earlier ones: a kept performer is not changed at all, and a timed one
keeps the frames of the bones that carry its earlier contacts.
:func:`group_report` measures every contact again on the final videos.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from mhvlib.contact import Command, Face, parse_commands
from mhvlib.editing.hold import lean_report
from mhvlib.editing.pipeline import Editor
from mhvlib.editing.position import PositionResult, edit_position_contacts
from mhvlib.editing.posture import torso_joints
from mhvlib.editing.result import EditParams, EditResult
from mhvlib.editing.scene import Contact, ContactEnd, Part, Performer, make_performer
from mhvlib.editing.stages import End, timed_holds
from mhvlib.errors import ParameterError, VideoError
from mhvlib.metrics import pair_metrics, penetration_depth, surface_gap
from mhvlib.mhv import MHV
from mhvlib.queries import QueryCache
from mhvlib.segmentation import Segment, segments_from_boundaries
from mhvlib.verdict import Verdict, verdict
from mhvlib.video import Video3D

__all__ = ["GroupResult", "contact_editor", "edit_group", "group_report", "group_verdicts",
           "step_lean"]


@dataclass(frozen=True, eq=False)
class GroupResult:
    """Outcome of :func:`edit_group`.

    Attributes
    ----------
    videos : tuple of Video3D
        Per performer, its edited video; all of one length (the timeline).
    contacts : tuple of Contact
        As given, with their commands.
    steps : tuple of EditResult
        Per contact, the edit that made it; its two performers are the contact's ends in
        the order the step edited them (:attr:`step_ends`), and its videos are the final
        ones (a later step may have edited a timed performer's other chain).
    step_ends : tuple of (ContactEnd, ContactEnd)
        Per step, the contact's ends as the step took them: the edited end first.
    roles : tuple of (str, str)
        Per step, what it could change of each end (:data:`~mhvlib.editing.stages.ROLES`).
    transforms : tuple of (4, 4) float64
        Per performer, the planar motion position editing applied to it.
    timeline : tuple of Segment
        The first contact's output segments.
    runtime_s : dict
        Seconds per step (``"contact 1"``, ...) and ``total``.
    """

    videos: tuple[Video3D, ...]
    contacts: tuple[Contact, ...]
    steps: tuple[EditResult, ...]
    step_ends: tuple[tuple[ContactEnd, ContactEnd], ...]
    roles: tuple[tuple[str, str], ...]
    transforms: tuple[np.ndarray, ...]
    timeline: tuple[Segment, ...]
    runtime_s: dict

    @property
    def n_output_frames(self) -> int:
        return len(self.videos[0])


def contact_editor(performers: Sequence[Performer], contact: Contact,
                   progress: Callable[[str], None] | None = None) -> Editor:
    """The :class:`~mhvlib.editing.pipeline.Editor` of one contact of a group on its own: its
    two performers with the contact's parts (as captured), the paper's edit of them.  What
    :func:`edit_group` runs for a first contact; an
    :class:`~mhvlib.viz.widgets.EditorPanel` over it tries its ``N_i`` and faces."""
    e0, e1 = contact.ends
    for e in (e0, e1):
        if not (0 <= e.performer < len(performers)
                and 0 <= e.part < len(performers[e.performer].parts)):
            raise ParameterError(f"contact end {e} names no part of the {len(performers)} "
                                 "performers")
    perfs = [Performer(performers[e.performer].video, (performers[e.performer].parts[e.part],))
             for e in (e0, e1)]
    return Editor(perfs, Contact((ContactEnd(0), ContactEnd(1)), slides=contact.slides),
                  progress)


def _swapped(commands: Sequence[Command]) -> tuple[Command, ...]:
    """The commands with their two faces exchanged (the contact's ends taken the other way)."""
    return tuple(Command(c.b, c.a) for c in commands)


def _turned(lateral: object, T: np.ndarray) -> object:
    """A part's lateral direction after its performer moved by ``T`` ("palm" turns itself)."""
    if isinstance(lateral, str):
        return lateral
    return T[:3, :3] @ np.asarray(lateral, dtype=np.float64)


def edit_group(performers: Sequence[Performer], contacts: Sequence[Contact],
               disc_counts: Sequence[int], params: EditParams | None = None,
               segments: Sequence[Sequence[int] | None] | None = None,
               stays: int | None = 0, kept: Sequence[int] = (),
               progress: Callable[[str], None] | None = None) -> GroupResult:
    """Edit several performers into several consistent contacts (docs/method.md §5.7).

    Parameters
    ----------
    performers : sequence of Performer
        From :func:`~mhvlib.editing.scene.make_performer`, each with every part that a
        contact names (their segments and MHVs as captured).
    contacts : sequence of Contact
        Each between two parts of two performers, with one command per segment.  The
        first joins two performers; each later one joins at least one performer that an
        earlier contact edited (so the group is edited as one connected scene).
    disc_counts : sequence of int
        ``N_i`` per segment of the first contact (docs/method.md §5.3); the later
        contacts run on its timeline.  Not used when the first contact has a ``kept``
        performer (its own counts are the timeline's).
    params : EditParams, optional
        For every step.
    segments : sequence of (boundaries or None), optional
        Per contact, its segment boundaries on the timeline (output frames), for a
        later contact whose phases are not the first's; None: the first contact's
        output segments.  The first contact's entry is ignored (its ends' parts carry
        their segments).
    stays : int or None, default: 0
        The performer position editing keeps in place in the first contact (it must be
        one of its ends); None: the paper's rule, its first end's performer moves.
        Performers brought in later are placed to the ones already edited.
    kept : sequence of int, optional
        Performers kept exactly as captured, in place, pose and time (a seated person
        being touched): the first contact then fits its other end to it (role ``"kept"``,
        its segments the timeline).  A kept performer must be an end of the first contact,
        and only one of its two ends.
    progress : callable, optional
        Called with a short message at every step and stage.

    Returns
    -------
    GroupResult

    Raises
    ------
    ParameterError
        A contact names an unknown performer or part, joins two performers of which
        none was edited before, or a later contact's commands and segments disagree; a
        performer is in no contact; a kept performer is not in the first contact.
    """
    perfs, cons = tuple(performers), tuple(contacts)
    p = EditParams() if params is None else params
    say = progress or (lambda _msg: None)
    if len(perfs) < 2 or not cons:
        raise ParameterError(f"a group edit needs two performers or more and one contact or "
                             f"more, got {len(perfs)} and {len(cons)}")
    if len({x.video.fps for x in perfs}) > 1:
        raise VideoError(f"the performers run at {sorted({x.video.fps for x in perfs})} fps; "
                         "resample them to one rate first (mhvlib.resample.resample_video)")
    for c, con in enumerate(cons):
        for e in con.ends:
            if not (0 <= e.performer < len(perfs) and 0 <= e.part < len(perfs[e.performer].parts)):
                raise ParameterError(f"contact {c + 1}'s end {e} names no part of the "
                                     f"{len(perfs)} performers")
        if not con.commands:
            raise ParameterError(f"contact {c + 1} has no commands; give one per segment")
    given = [None] * len(cons) if segments is None else list(segments)
    if len(given) != len(cons):
        raise ParameterError(f"{len(cons)} contacts but {len(given)} segment lists")
    missing = sorted(set(range(len(perfs))) - {e.performer for con in cons for e in con.ends})
    if missing:
        raise ParameterError(f"performers {missing} are in no contact; leave them out")
    first = {e.performer for e in cons[0].ends}
    if set(kept) - first:
        raise ParameterError(f"kept performers {sorted(set(kept) - first)} are not in the first "
                             "contact; a kept performer's timeline is the group's, so put a "
                             "contact of it first")
    t_all = time.perf_counter()
    videos: dict[int, Video3D] = {}
    transforms = [np.eye(4) for _ in perfs]
    used: set[tuple[int, int]] = set()  # (performer, part) pairs an earlier contact edited
    steps, step_ends, roles, rt = [], [], [], {}
    timeline: tuple[Segment, ...] = ()
    for c, con in enumerate(cons):
        t = time.perf_counter()
        ends, cmds = tuple(con.ends), parse_commands(con.commands)
        if c == 0:
            if stays is not None and stays not in (ends[0].performer, ends[1].performer):
                raise ParameterError(f"stays={stays} is not an end of the first contact "
                                     f"(performers {ends[0].performer} and {ends[1].performer})")
            held = [e.performer in kept for e in ends]
            if all(held):
                raise ParameterError(f"both performers of the first contact are kept "
                                     f"({list(kept)}); one of them must be edited")
            if any(held):  # the kept one is the second end and the timeline is its own
                if held[0]:
                    ends, cmds = (ends[1], ends[0]), _swapped(cmds)
                role = ("edit", "kept")
            else:
                if stays is not None and ends[0].performer == stays:  # the second stays put
                    ends, cmds = (ends[1], ends[0]), _swapped(cmds)
                role = ("edit", "edit")
            step_perfs = [Performer(perfs[e.performer].video,
                                    (perfs[e.performer].parts[e.part],)) for e in ends]
        else:
            known = [e.performer in videos for e in ends]
            if not any(known):
                raise ParameterError(
                    f"contact {c + 1} joins performers {ends[0].performer} and "
                    f"{ends[1].performer}, neither edited by an earlier contact; order the "
                    "contacts so that each later one joins the scene made so far")
            if all(known):
                keep = _kept_end(perfs, ends, used, kept)
                role = ("timed", "kept")
            else:
                keep = known.index(True)
                role = ("edit", "kept")
            if keep == 0:
                ends, cmds = (ends[1], ends[0]), _swapped(cmds)
            timed_segs = _timeline_segments(given[c], timeline, videos[ends[1].performer], c)
            if len(timed_segs) != len(cmds):
                raise ParameterError(
                    f"contact {c + 1} has {len(cmds)} commands but {len(timed_segs)} segments "
                    "on the timeline; give its segment boundaries (segments=) or one command "
                    "per segment")
            step_perfs = []
            for e in ends:
                part = perfs[e.performer].parts[e.part]
                if e.performer in videos:  # edited already: on the timeline
                    made = make_performer(videos[e.performer], part.interest,
                                          _turned(part.lateral, transforms[e.performer]),
                                          list(timed_segs))
                    if role[0] == "timed" and e is ends[0]:  # its earlier parts, held (§5.7)
                        made = Performer(made.video, made.parts + tuple(
                            Part(q.interest, timed_segs, (), q.lateral, q.main)
                            for q in (perfs[e.performer].parts[u] for w, u in sorted(used)
                                      if w == e.performer and u != e.part)))
                    step_perfs.append(made)
                else:
                    if len(part.segments) != len(cmds):
                        raise ParameterError(
                            f"contact {c + 1}: performer {e.performer}'s part has "
                            f"{len(part.segments)} motion segments but the contact has "
                            f"{len(cmds)} commands; give its segments to make_performer")
                    step_perfs.append(Performer(perfs[e.performer].video, (part,)))
        say(f"contact {c + 1} of {len(cons)}: performers {ends[0].performer} and "
            f"{ends[1].performer}, {role[0]} / {role[1]}")
        given_pos = None
        if role[0] == "edit":
            given_pos = _position_from_contacts(perfs, cons, ends, videos, transforms, timeline,
                                                given, p, (c, step_perfs[1].parts[0].mhvs[0]))
        others = [v for k, v in videos.items() if k not in (ends[0].performer, ends[1].performer)]
        ed = Editor(step_perfs, Contact((ContactEnd(0), ContactEnd(1)), slides=con.slides), say,
                    role, given_pos,
                    others if role[1] == "kept" else ())
        ns = disc_counts if role == ("edit", "edit") else [lo for lo, _ in ed.disc_ranges()]
        res = ed.edit(cmds, ns, p)
        if c == 0:
            timeline = res.segments
        for k, e in enumerate(ends):
            videos[e.performer] = res.videos[k]
            used.add((e.performer, e.part))
        if role[0] != "timed":
            transforms[ends[0].performer] = res.position.transform @ transforms[ends[0].performer]
        steps.append(res)
        step_ends.append(ends)
        roles.append(role)
        rt[f"contact {c + 1}"] = time.perf_counter() - t
    final = tuple(videos[k] for k in range(len(perfs)))
    steps = [replace(s, videos=tuple(final[e.performer] for e in ends))
             for s, ends in zip(steps, step_ends)]
    rt["total"] = time.perf_counter() - t_all
    say(f"group done: {len(final[0])} frames, {len(cons)} contacts in {rt['total']:.2f} s")
    return GroupResult(final, tuple(replace(con, commands=parse_commands(con.commands))
                                    for con in cons),
                       tuple(steps), tuple(step_ends), tuple(roles), tuple(transforms),
                       timeline, rt)


def _position_from_contacts(perfs: Sequence[Performer], cons: Sequence[Contact],
                            ends: Sequence[ContactEnd], videos: dict, transforms: Sequence,
                            timeline: Sequence[Segment], given: Sequence, p: EditParams,
                            current: tuple[int, MHV]) -> PositionResult | None:
    """Position editing of ``ends[0]``'s performer from every contact it has with
    ``ends[1]``'s (:func:`~mhvlib.editing.position.edit_position_contacts`).  A newcomer
    to a partner edited already, touching a side face whose lateral is a direction,
    comes from that side (``approach``).  None when there is only this one contact and
    no such side (the Editor's own position editing, the paper's).  ``current``: this
    contact's index and the partner's first MHV the step built already."""
    mover, partner = ends[0].performer, ends[1].performer
    pairs, approach = [], None
    for c, con in enumerate(cons):
        who = [e.performer for e in con.ends]
        if sorted(who) != sorted([mover, partner]):
            continue
        e_m, e_p = (con.ends if who[0] == mover else con.ends[::-1])
        cmd = parse_commands(con.commands)[0]
        fm, fp = (cmd.a, cmd.b) if who[0] == mover else (cmd.b, cmd.a)
        pm = perfs[mover].parts[e_m.part]
        pp = perfs[partner].parts[e_p.part]
        if partner in videos:  # edited already: its part's first MHV on the timeline
            lat_p = _turned(pp.lateral, transforms[partner])
            if c == current[0]:  # this contact's: the step has it
                mhv_p = current[1]
            else:
                segs = _timeline_segments(given[c], timeline, videos[partner], c)
                mhv_p = make_performer(videos[partner], pp.interest, lat_p,
                                       [segs[0]]).parts[0].mhvs[0]
        else:
            lat_p, mhv_p = pp.lateral, pp.mhvs[0]
        pairs.append((pm.mhvs[0], mhv_p, fm, fp, pm.lateral, lat_p))
        if (len(pairs) == 1 and partner in videos and fp is Face.ZERO
                and not isinstance(lat_p, str)
                and np.linalg.norm(np.asarray(lat_p, dtype=np.float64)[:2]) > 1e-6):
            approach = np.asarray(lat_p, dtype=np.float64)  # a side face: come from that side
    if len(pairs) < 2 and approach is None:
        return None
    return edit_position_contacts(pairs, p.envelope_spacing, p.rotate, approach=approach)


def _kept_end(perfs: Sequence[Performer], ends: Sequence[ContactEnd],
              used: set[tuple[int, int]], kept: Sequence[int] = ()) -> int:
    """Of a contact between two performers edited already, the end kept as it is: a
    performer kept as captured, else the one whose part an earlier contact edited, else a
    part that stays, else the second."""
    held = [e.performer in kept for e in ends]
    if all(held):
        raise ParameterError(f"both ends of a contact are kept performers ({list(kept)}); "
                             "one of them must be edited")
    if any(held):
        return held.index(True)
    before = [(e.performer, e.part) in used for e in ends]
    if all(before):
        raise ParameterError(
            f"both ends of the contact between performers {ends[0].performer} and "
            f"{ends[1].performer} were edited by earlier contacts; one of them must be a "
            "part no earlier contact used, which this contact fits to the other")
    if any(before):
        return before.index(True)
    still = [all(m.still for m in perfs[e.performer].parts[e.part].mhvs) for e in ends]
    return still.index(True) if any(still) else 1


def _timeline_segments(given: Sequence[int] | None, timeline: Sequence[Segment],
                       video: Video3D, c: int) -> tuple[Segment, ...]:
    """A later contact's segments on the timeline: the boundaries given, or the first's."""
    if given is None:
        return tuple(timeline)
    try:
        return segments_from_boundaries([int(x) for x in given], len(video))
    except (TypeError, ValueError) as err:
        raise ParameterError(f"contact {c + 1}'s segment boundaries {given!r} are not frame "
                             f"numbers of the {len(video)}-frame timeline") from err


def group_report(result: GroupResult) -> dict:
    """Every contact measured again on the final videos, as a JSON-ready dict.

    Keys: ``contacts`` (per contact: its performers, commands, roles, and the
    :class:`~mhvlib.metrics.PairMetrics` of its two final videos on its contact frames:
    ``max_contact_gap_mm``, ``max_surface_gap_mm``, ``max_penetration_mm`` ...; and
    ``surface_gap_every_frame_mm``, the surface gap on every output frame: the approach),
    ``pairs_penetration_mm`` (per pair of performers, the deepest vertex of either inside
    the other over every output frame), ``total_frames`` and ``runtime_s``.
    """
    cache = QueryCache()
    out = []
    for c, (res, ends, role) in enumerate(zip(result.steps, result.step_ends, result.roles)):
        ea, eb = res.videos
        m = pair_metrics(list(ea.frames), list(eb.frames), res.points[0], res.points[1],
                         res.contact_frames, *res.interests, ea, eb, cache)
        ia, ib = res.interests
        every = [surface_gap(fa, fb, ia.vertex_mask(fa, ea.skeleton),
                             ib.vertex_mask(fb, eb.skeleton), cache)
                 for fa, fb in zip(ea.frames, eb.frames)]
        entry = {"contact": c + 1, "performers": [e.performer for e in ends],
                 "commands": [str(x) for x in res.commands], "roles": list(role),
                 "slides": res.contact.slides, **m.as_dict(),
                 "surface_gap_every_frame_mm": (np.array(every) * 1e3).round(3).tolist()}
        out.append(entry)
    pairs = {}
    n = len(result.videos)
    for i in range(n):
        for j in range(i + 1, n):
            va, vb = result.videos[i], result.videos[j]
            depth = max(penetration_depth(fa, fb, cache) for fa, fb in zip(va.frames, vb.frames))
            pairs[f"{i}-{j}"] = round(depth * 1e3, 3)
    return {"contacts": out, "pairs_penetration_mm": pairs,
            "total_frames": result.n_output_frames,
            "runtime_s": {k: round(v, 3) for k, v in result.runtime_s.items()}}


def group_verdicts(result: GroupResult, report: dict | None = None) -> list[Verdict]:
    """Whether each contact of a group edit is good (:func:`mhvlib.verdict.verdict` per step),
    its surfaces judged on the final videos (``report``: :func:`group_report`'s, made when
    not given), the rest (joint change, distortion, timing, feet, jerk) on the step's own
    edit."""
    report = group_report(result) if report is None else report
    return [verdict(step, {"after": {k: c[k] for k in ("max_surface_gap_mm",
                                                          "max_penetration_mm")}})
            for step, c in zip(result.steps, report["contacts"])]


def step_lean(result: GroupResult, step: int) -> dict | None:
    """:func:`~mhvlib.editing.hold.lean_report` of a ``"timed"`` step of a group edit: how far
    its performer's torso leaned and how far the bones carrying its earlier contacts moved,
    per output frame (docs/method.md §5.7); None for a step that is not timed or holds
    nothing.  ``step`` counts from 0 (the first contact's is never timed)."""
    if not 0 <= step < len(result.steps):
        raise ParameterError(f"step {step} is not one of the {len(result.steps)} steps")
    if result.roles[step][0] != "timed":
        return None
    who = result.steps[step].performers[0]
    perf = result.step_ends[step][0].performer
    new = who.parts[0]  # the step's own part, then the earlier ones it held
    holds = timed_holds(End(perf, who, new))
    if not holds:
        return None
    sk = who.video.skeleton
    out = lean_report(who.video, result.videos[perf], holds, torso_joints(sk, new.main))
    out["bones"] = [sk.names[h.bone] for h in holds]
    return out
