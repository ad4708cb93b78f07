import pytest
from a1_core.layouts import Layout
from a1_core.states import STATE_DIMS, STATE_NAMES

# the paper's nine feedback states in canonical order; a state added to the registry comes after them
PAPER_STATES = (
    "joint_position",
    "gravity_vector",
    "base_linear_velocity",
    "base_angular_velocity",
    "foot_position",
    "base_position",
    "foot_contact",
    "joint_torque",
    "joint_velocity",
)
ADDED = sum(STATE_DIMS[name] for name in STATE_NAMES[len(PAPER_STATES) :])  # dims of states beyond the paper's


def test_the_papers_nine_states_come_first_in_canonical_order_and_sum_to_64():
    assert STATE_NAMES[: len(PAPER_STATES)] == PAPER_STATES
    assert sum(STATE_DIMS[name] for name in PAPER_STATES) == 64


@pytest.mark.parametrize(
    ("name", "phase", "size"),
    [
        ("full", False, 64 + ADDED),
        ("full", True, 66 + ADDED),
        ("recovery", False, 15),
        ("trot", True, 20),
        ("bound", True, 23),
        ("pace", True, 23),  # the bounding set, as the paper says
        ("gallop", True, 23),
        ("irrelevant", False, 43 + ADDED),  # every state not key to bounding
    ],
)
def test_named_layout_sizes(name, phase, size):
    layout = Layout.named(name, phase=phase)
    assert layout.size == size
    assert layout.entries[-1].stop == size
    assert Layout.from_dict(layout.to_dict()) == layout


def test_custom_lists_are_put_in_canonical_order_and_checked():
    layout = Layout(("joint_velocity", "gravity_vector"))
    assert layout.states == ("gravity_vector", "joint_velocity")
    assert layout.slice_of("joint_velocity") == slice(3, 15)
    with pytest.raises(ValueError, match="unknown feedback states"):
        Layout(("gravity",))
    with pytest.raises(ValueError, match="twice"):
        Layout(("gravity_vector", "gravity_vector"))
    with pytest.raises(ValueError, match="does not match"):
        Layout.from_dict({"states": ["gravity_vector"], "size": 4})


def test_history_layout():
    layout = Layout.named("trot", phase=True, history_length=2, history_spacing=4)
    assert layout.size == 18 * 3 + 2
    assert layout.history_offsets == (0, 4, 8)
    assert [e.label for e in layout.entries][3] == "joint_position[-1]"
