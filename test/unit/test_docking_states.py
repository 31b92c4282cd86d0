"""Every state a docking core can report has a DockingState constant of the same name and
string (msg/DockingState.msg, parsed here: no build needed), and bagplot draws each in a
colour of its own."""
import re
from pathlib import Path

from autocharge.analysis import bagplot
from autocharge.docking import server, smooth, thesis, two_phase, types, undocking

MSG = Path(__file__).resolve().parents[2] / "msg" / "DockingState.msg"


def msg_constants():
    """{NAME: value} of the message's string constants (a constant takes the rest of its line)."""
    return dict(re.findall(r"^string ([A-Z][A-Z0-9_]*)=(\S+)\s*$", MSG.read_text(), re.M))


def module_states(module, states):
    """{NAME: value} of the module's own constants whose value is one of ``states``."""
    return {name: value for name, value in vars(module).items()
            if name.isupper() and isinstance(value, str) and value in states}


CORES = ((smooth, smooth.SMOOTH_STATES), (two_phase, two_phase.PHASES),
         (thesis, thesis.THESIS_STATES), (undocking, undocking.UNDOCKING_STATES),
         (types, types.FINAL_STATES + (types.WAITING_FOR_CHARGE,)), (server, (server.IDLE,)))


def test_the_message_has_a_constant_for_every_state_of_every_core():
    constants = msg_constants()
    for module, states in CORES:
        for state in states:
            assert state in constants.values(), "%s: %s" % (module.__name__, state)
        # and the module's named state constants carry the message's names
        for name, value in module_states(module, states).items():
            assert constants.get(name) == value, "%s.%s" % (module.__name__, name)


def test_the_message_constants_are_the_node_states_and_nothing_else():
    # 17 by hand: 1 idle, smooth 4 own, thesis 4 own phases, 4 shared (docked,
    # waiting_for_charge, charging, failed), undocking 4 own
    assert len(server.NODE_STATES) == 17
    assert sorted(msg_constants().values()) == sorted(server.NODE_STATES)


def test_bagplot_colours_every_state_in_a_colour_of_its_own():
    colours = bagplot.PHASE_COLOURS
    assert set(colours) == set(server.NODE_STATES)
    assert len(set(colours.values())) == len(colours)
