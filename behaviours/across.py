"""The field across the rows, as the aisles showed it: what the robot saw beside it, and whether it left an aisle out.

``SeenAcross`` runs in the field mission's Sense, after ``Localise``: every
scan made between two plant lines adds the lines it saw across and the
aisle the robot is in, an aisle counting as visited once the robot ran
along it (``estimation/across.py``), for the whole mission.
``AislesLeft`` is the check the field's end makes with it
(``trees/field_picking.yaml``): a mission that ends with an aisle seen and
never picked has not found the field's end, and says so; ``AskToPutIn``
names, for the call it makes then, the aisle left that the operator is
to put the robot in.
"""

from __future__ import annotations

from rowpilot.core import keys
from rowpilot.core.values import PutIn
from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.estimation.across import NO_ACROSS, Across, FieldAcross
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.plantlines import PlantLines

__all__ = ["SeenAcross", "AislesLeft", "AskToPutIn"]

_ACROSS = PortInformation(Across, description="the plant lines seen across from the aisles (rows frame y, in pitches) "
                                              "and the aisles the robot was in")
_LATTICE = PortInformation(Lattice, description="the localiser's aisle width and pitch, m")


class SeenAcross(Leaf):
    """Gather, once per scan, the plant lines seen across from inside an aisle and the aisles the robot ran along.

    Reads: ``pose``, ``lines``, ``lattice``, ``aisle`` (the localiser's).
    Writes: ``across`` (an :class:`~rowpilot.estimation.across.Across`,
    a new value only when it changed). Returns: SUCCESS.

    Args:
        confirm: scans between two lines that must see a line before it counts.
        merge: m within which two sightings are the same line.
        run: m the robot must run along an aisle, between its lines, before it counts as visited (a robot put
            back at an aisle's end facing out leaves it after a metre: no visit).
    """

    INPUT_PORTS = {"pose": PortInformation(Pose, description="the pose estimate, rows frame"),
                   "lines": PortInformation(PlantLines, description="the plant lines of the last scan (FitRows')"),
                   "lattice": _LATTICE,
                   "aisle": PortInformation(int, description="the localiser's aisle: 0 the start aisle, counting to the right")}
    OUTPUT_PORTS = {"across": _ACROSS}
    WIRING = {"pose": keys.POSE, "lines": keys.ROW_LINES, "lattice": keys.POSE_LATTICE, "aisle": keys.POSE_AISLE,
              "across": keys.FIELD_ACROSS}

    def __init__(self, name: str | None = None, confirm: int = 3, merge: float = 0.15, run: float = 3.0) -> None:
        super().__init__(name or "Seen across")
        self.field = FieldAcross(merge=merge, confirm=confirm, run=run)
        self.confirm, self.merge, self.run = confirm, merge, run
        self._scan: float | None = None

    def setup(self, **kwargs: object) -> None:
        self.field = FieldAcross(merge=self.merge, confirm=self.confirm, run=self.run)
        self._scan = None
        self.bb.across = NO_ACROSS

    def update(self) -> Status:
        found, pose, lattice = self.read("lines"), self.read("pose"), self.read("lattice")
        if found is None or pose is None or lattice is None or found.time == self._scan:
            return SUCCESS
        self._scan = found.time
        if self.field.see(pose, found, lattice.pitch, self.read("aisle")):
            value = self.field.value
            self.bb.across = value
            self.feedback_message = f"{len(value.lines)} lines across, in aisles {sorted(value.visited)}"
        return SUCCESS


class AislesLeft(Leaf):
    """Test whether an aisle was seen from the others and never picked: a corridor between two lines seen, never in it.

    The aisles are the localiser's lattice's (aisle ``k`` at ``y = -k *
    pitch``; :meth:`~rowpilot.estimation.across.Across.unpicked`).

    Reads: ``across``, ``lattice``. Returns: SUCCESS when such an aisle
    exists (the feedback message names them), else FAILURE.

    Args:
        narrow: aisle widths; two lines seen closer are no aisle between them.
        wide: aisle widths; nor are two farther apart (a line missed between).
    """

    INPUT_PORTS = {"across": _ACROSS, "lattice": _LATTICE}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"across": keys.FIELD_ACROSS, "lattice": keys.POSE_LATTICE}

    def __init__(self, name: str | None = None, narrow: float = 0.5, wide: float = 1.5) -> None:
        super().__init__(name or "Aisles seen, not picked?")
        if not 0 < narrow < wide:
            raise ValueError("need 0 < narrow < wide")
        self.narrow, self.wide = narrow, wide

    def aisles_left(self) -> list[int]:
        """The aisles of the lattice seen beside and never picked."""
        across = self.read("across", NO_ACROSS)
        return (across or NO_ACROSS).unpicked(self.read("lattice"), self.narrow, self.wide)

    def update(self) -> Status:
        left = self.aisles_left()
        if not left:
            self.feedback_message = "every aisle seen was picked"
            return FAILURE
        self.feedback_message = f"aisles {', '.join(map(str, left))} seen beside, never picked"
        return SUCCESS


class AskToPutIn(AislesLeft):
    """Name the aisle a call for help asks the operator to put the robot in: the aisle left nearest the robot.

    ``AislesLeft``'s aisles, with its ``narrow`` and ``wide``.

    A person answering "aisles seen beside were never picked" carries the
    robot to one of them, often several aisles from where it stood; the
    localiser, which otherwise puts the robot in the aisle nearest its
    estimate, takes it to be in this one at the answer (``put_in``, with the
    answers count it is for: a later call's answer does not take it).

    Reads: ``across``, ``lattice``, ``aisle`` (the localiser's now),
    ``answers``. Writes: ``put_in``. Returns: SUCCESS when an aisle is left
    (the feedback message names it), else FAILURE (``put_in`` untouched).

    Args:
        narrow: aisle widths; two lines seen closer are no aisle between them.
        wide: aisle widths; nor are two farther apart (a line missed between).
    """

    INPUT_PORTS = {"across": _ACROSS, "lattice": _LATTICE,
                   "aisle": PortInformation(int, description="the localiser's aisle: 0 the start aisle, counting to the right"),
                   "answers": PortInformation(int, description="calls for help answered since the start")}
    OUTPUT_PORTS = {"put_in": PortInformation(PutIn, description="the aisle the call asks the robot to be put in, "
                                                                 "and the answers count it is for")}
    WIRING = {"across": keys.FIELD_ACROSS, "lattice": keys.POSE_LATTICE, "aisle": keys.POSE_AISLE,
              "answers": keys.HELP_ANSWERS, "put_in": keys.POSE_PUT_IN}

    def __init__(self, name: str | None = None, narrow: float = 0.5, wide: float = 1.5) -> None:
        super().__init__(name or "Ask to be put in the aisle left", narrow, wide)

    def update(self) -> Status:
        left = self.aisles_left()
        if not left:
            self.feedback_message = "no aisle left"
            return FAILURE
        here = self.read("aisle", 0)
        aisle = min(left, key=lambda k: (abs(k - here), k))
        self.bb.put_in = PutIn(aisle, int(self.read("answers", 0)))
        self.feedback_message = f"put in aisle {aisle}"
        return SUCCESS
