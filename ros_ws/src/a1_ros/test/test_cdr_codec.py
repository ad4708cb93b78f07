"""The generic CDR codec against rosbags' serialiser and deserialiser, for random messages of every type the
stack sends or records: bytes equal, fields equal, either byte order, and every cut of the bytes an error."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from a1_core.typestore import typestore
from a1_ros.cdr_codec import PRIMITIVES, CdrError, Decoder, Encoder, fields_of
from rosbags.typesys.store import Nodetype

TYPES = (
    "rosgraph_msgs/msg/Clock",
    "sensor_msgs/msg/JointState",
    "sensor_msgs/msg/Imu",
    "nav_msgs/msg/Odometry",
    "a1_msgs/msg/FootContacts",
    "a1_msgs/msg/FeedbackState",
    "a1_msgs/msg/JointTargets",
    "a1_msgs/msg/PolicyStep",
    "a1_msgs/msg/GroundTruthFeet",
    "a1_msgs/msg/SensorSamples",
    "a1_msgs/msg/StateImportance",
    "tf2_msgs/msg/TFMessage",
    "std_msgs/msg/String",
)
_INT_RANGES = {"B": (0, 255), "b": (-128, 127), "H": (0, 2**16 - 1), "h": (-(2**15), 2**15 - 1)}
_INT_RANGES |= {"I": (0, 2**32 - 1), "i": (-(2**31), 2**31 - 1), "Q": (0, 2**63), "q": (-(2**63), 2**63 - 1)}
_NUMPY = {"B": np.uint8, "b": np.int8, "H": np.uint16, "h": np.int16, "I": np.uint32, "i": np.int32}
_NUMPY |= {"Q": np.uint64, "q": np.int64, "f": np.float32, "d": np.float64, "?": np.bool_}


def random_value(field, rng: np.random.Generator):
    node, detail = field
    if node == Nodetype.BASE:
        if detail[0] == "string":
            return "".join(rng.choice(list("ab_/é9"), size=int(rng.integers(0, 8))))
        code = PRIMITIVES[detail[0]]
        if code == "?":
            return bool(rng.integers(2))
        if code in "fd":
            value = float(rng.normal() * 100)
            return float(np.float32(value)) if code == "f" else value
        low, high = _INT_RANGES[code]
        return int(rng.integers(low, high, endpoint=True))
    if node == Nodetype.NAME:
        return {name: random_value(f, rng) for name, f in fields_of(detail)}
    element, size = detail
    count = size if node == Nodetype.ARRAY else int(rng.integers(0, 5))
    return [random_value(element, rng) for _ in range(count)]


def to_rosbags(type_name: str, value: dict):
    """The rosbags message of a nested dict (numeric arrays as numpy, as rosbags keeps them)."""
    kwargs = {}
    for name, (node, detail) in fields_of(type_name):
        v = value[name]
        if node == Nodetype.NAME:
            v = to_rosbags(detail, v)
        elif node in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            enode, edetail = detail[0]
            if enode == Nodetype.NAME:
                v = [to_rosbags(edetail, item) for item in v]
            elif edetail[0] != "string":
                v = np.array(v, dtype=_NUMPY[PRIMITIVES[edetail[0]]])
        kwargs[name] = v
    return typestore().types[type_name](**kwargs)


def leaves(field, value) -> list:
    node, detail = field
    if node == Nodetype.BASE:
        return [value]
    if node == Nodetype.NAME:
        return [x for name, f in fields_of(detail) for x in leaves(f, value[name])]
    return [x for item in value for x in leaves(detail[0], item)]


def assert_decoded(field, decoded, value) -> None:
    """What the Decoder documents: numbers as numpy arrays, strings as str and tuples, mixed records as tuples."""
    node, detail = field
    if node == Nodetype.BASE or (node == Nodetype.SEQUENCE and detail[0] == (Nodetype.BASE, ("string", 0))):
        assert decoded == (tuple(value) if isinstance(value, list) else value)
    elif isinstance(decoded, np.ndarray):
        expected = np.array(leaves(field, value), dtype=decoded.dtype)
        np.testing.assert_array_equal(decoded.ravel(), expected)
    else:  # a message of mixed fields: a tuple, one entry per field
        for (name, f), part in zip(fields_of(detail), decoded, strict=True):
            assert_decoded(f, part, value[name])


def decodable(type_name: str) -> list[tuple[str, tuple]]:
    """Top-level fields the Decoder reads whole (a sequence of mixed messages is read by its parts)."""
    found = []
    for name, field in fields_of(type_name):
        node, detail = field
        mixed_sequence = node in (Nodetype.ARRAY, Nodetype.SEQUENCE) and detail[0][0] == Nodetype.NAME
        if not mixed_sequence or len({type(x) for x in leaves(detail[0], random_value(detail[0], RNG))}) == 1:
            found.append((name, field))
    return found


RNG = np.random.default_rng(0)


@pytest.mark.parametrize("type_name", TYPES)
def test_encoder_bytes_equal_rosbags_and_decoder_reads_back_every_field(type_name):
    store = typestore()
    for seed in range(6):
        rng = np.random.default_rng(seed)
        value = {name: random_value(f, rng) for name, f in fields_of(type_name)}
        message = to_rosbags(type_name, value)
        reference = bytes(store.serialize_cdr(message, type_name))
        assert Encoder(type_name, value, {}).data == reference
        fields = decodable(type_name)
        decoder = Decoder(type_name, [name for name, _ in reversed(fields)])  # any order
        for data in (reference, bytes(store.serialize_cdr(message, type_name, little_endian=False))):
            for (name, field), decoded in zip(reversed(fields), decoder.decode(data), strict=True):
                assert_decoded(field, decoded, value[name])


def test_packed_blocks_are_what_rosbags_reads():
    store = typestore()
    prototype = {"header": {"frame_id": "odom"}, "child_frame_id": "base_link"}
    blocks = {"stamp": "header.stamp", "orientation": "pose.pose.orientation", "cov": "twist.covariance"}
    encoder = Encoder("nav_msgs/msg/Odometry", prototype, blocks)
    data = encoder.pack(stamp=(12, 345), orientation=[0.1, 0.2, 0.3, 0.9], cov=np.arange(36.0).tolist())
    msg = store.deserialize_cdr(data, "nav_msgs/msg/Odometry")
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (12, 345, "odom")
    assert msg.child_frame_id == "base_link"
    o = msg.pose.pose.orientation
    assert [o.x, o.y, o.z, o.w] == [0.1, 0.2, 0.3, 0.9]
    np.testing.assert_array_equal(msg.twist.covariance, np.arange(36.0))


def test_a_block_over_a_string_or_an_unknown_field_is_refused():
    with pytest.raises(ValueError, match="spans a string"):
        Encoder("a1_msgs/msg/FeedbackState", {"name": "phase", "values": [0.0]}, {"all": ""})
    with pytest.raises(KeyError, match="no numbers at 'header.seq'"):
        Encoder("a1_msgs/msg/FeedbackState", {}, {"x": "header.seq"})
    with pytest.raises(KeyError, match="has no field"):
        Encoder("a1_msgs/msg/FeedbackState", {"nmae": "phase"}, {})
    with pytest.raises(KeyError, match="not in the typestore"):
        Decoder("a1_msgs/msg/NoSuchType", ["step"])
    with pytest.raises(ValueError, match="name its parts"):
        Decoder("tf2_msgs/msg/TFMessage", ["transforms"])


def test_every_cut_of_a_message_is_a_cdr_error():
    data = bytes(typestore().serialize_cdr(to_rosbags_joint_state(), "sensor_msgs/msg/JointState"))
    decoder = Decoder("sensor_msgs/msg/JointState", ["header.stamp", "name", "position", "velocity", "effort"])
    decoder.decode(data)
    for length in range(len(data)):
        with pytest.raises(CdrError, match="truncated"):
            decoder.decode(data[:length])


def to_rosbags_joint_state():
    value = {
        "header": {"stamp": {"sec": 3, "nanosec": 4}, "frame_id": "base_link"},
        "name": ["a", "bb", "ccc"],
        "position": [1.0, 2.0, 3.0],
        "velocity": [4.0, 5.0, 6.0],
        "effort": [7.0, 8.0, 9.0],
    }
    return to_rosbags("sensor_msgs/msg/JointState", value)


def test_text_that_is_not_utf8_is_a_cdr_error():
    data = bytearray(Encoder("a1_msgs/msg/FeedbackState", {"name": "phase"}, {}).data)
    data[data.index(b"phase")] = 0xFF
    with pytest.raises(CdrError, match="'name' is not UTF-8"):
        Decoder("a1_msgs/msg/FeedbackState", ["name"]).decode(bytes(data))


def test_final_xcdr2_aligns_float64_to_four_bytes():
    """An XCDR2 FeedbackState built by hand: after the 4-byte count the values follow at once (XCDR1 would pad to 8)."""
    body = struct.pack("<iI", 7, 8) + struct.pack("<I", 1) + b"\0"  # stamp, empty frame id
    body += b"\0" * 3 + struct.pack("<I", 6) + b"phase\0"  # name
    body += b"\0" * 2 + struct.pack("<II", 41, 2) + struct.pack("<2d", 0.5, -0.25)  # step, values
    assert (len(body) - 16) % 8 == 4  # the values start 4 bytes past an 8-byte boundary
    stamp, name, step, values = Decoder("a1_msgs/msg/FeedbackState", ["header.stamp", "name", "step", "values"]).decode(
        bytes([0, 7, 0, 0]) + body
    )
    assert (stamp, name, step) == ((7, 8), "phase", 41)
    np.testing.assert_array_equal(values, [0.5, -0.25])
    with pytest.raises(CdrError, match="XCDR2 arrays of strings or messages"):
        Decoder("a1_msgs/msg/FootContacts", ["force"]).decode(bytes([0, 7, 0, 0]) + body)


def test_a_decoder_reads_each_messages_own_names_after_remembering_the_last():
    """The string-sequence shortcut (the last names' bytes kept) never returns a previous message's names."""
    store, decoder = typestore(), Decoder("sensor_msgs/msg/JointState", ["name", "position"])
    cases = [("base", ["a", "b"]), ("base", ["a", "c"]), ("base", ["a", "b"]), ("odd frame", ["a", "b"])]
    cases += [("base", ["a", "b", "d"]), ("base", ["a"]), ("base", [])]
    for frame, names in cases * 2:
        value = {"header": {"stamp": {"sec": 1, "nanosec": 2}, "frame_id": frame}, "name": names}
        value |= {"position": [float(len(n)) for n in names], "velocity": [], "effort": []}
        decoded_names, position = decoder.decode(bytes(store.serialize_cdr(to_rosbags(TYPE_JS, value), TYPE_JS)))
        assert decoded_names == tuple(names)
        np.testing.assert_array_equal(position, [float(len(n)) for n in names])


TYPE_JS = "sensor_msgs/msg/JointState"


def test_xcdr2_arrays_of_strings_or_messages_are_refused_not_misread():
    """XCDR2 puts a DHEADER before such arrays; reading its byte length as a count would be garbage."""
    names = Decoder("a1_msgs/msg/StateImportance", ["names"])
    xcdr2 = bytes([0, 7, 0, 0]) + Encoder("a1_msgs/msg/StateImportance", {"names": ["a", "b"]}, {}).data[4:]
    with pytest.raises(CdrError, match="XCDR2 arrays of strings or messages"):
        names.decode(xcdr2)
    skipped = Decoder("a1_msgs/msg/FootContacts", ["header.stamp"])  # a skipped Vector3[] is refused too
    with pytest.raises(CdrError, match="XCDR2 arrays"):
        skipped.decode(bytes([0, 7, 0, 0]) + Encoder("a1_msgs/msg/FootContacts", {}, {}).data[4:])


def test_a_huge_declared_count_is_refused_at_once():
    body = struct.pack("<I", 2**32 - 1)  # status_list: 4 billion GoalStatus records in 4 bytes
    with pytest.raises(CdrError, match="declares 4294967295 elements"):
        Decoder("action_msgs/msg/GoalStatusArray", []).decode(bytes([0, 1, 0, 0]) + body)
    names = struct.pack("<iI", 0, 0) + struct.pack("<I", 1) + b"\0" + b"\0" * 3 + struct.pack("<I", 2**31)
    with pytest.raises(CdrError, match="declares 2147483648 strings"):
        Decoder(TYPE_JS, ["name"]).decode(bytes([0, 1, 0, 0]) + names)


def test_overlapping_paths_are_refused():
    with pytest.raises(ValueError, match="overlap"):
        Decoder("a1_msgs/msg/FeedbackState", ["header", "header.stamp"])
    with pytest.raises(ValueError, match="overlap"):
        Decoder("a1_msgs/msg/FeedbackState", ["step", "step"])
