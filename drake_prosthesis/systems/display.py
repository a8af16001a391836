"""What a hand controller shows its user: the hand state codes of its ``display`` output.

Both controllers (:mod:`.semi_autonomous`, :mod:`.sequential_control`) write these codes and
the :class:`~drake_prosthesis.systems.virtual_user.VirtualUser` reads them. The display vector
of the semi-autonomous controller is [state, suggested object (class index, -1 none), approach
(index into ``vocabulary.APPROACHES``, -1 none), message]; that of sequential control is
[state, 1].
"""

from enum import IntEnum


class HandState(IntEnum):
    """Hand state codes of a controller's ``display`` (and ``state``) output."""

    IDLE = 0
    RECOGNIZING = 1
    SUGGESTING = 2
    PRESHAPING = 3
    CLOSING = 4
    HOLDING = 5
    OPENING = 6
