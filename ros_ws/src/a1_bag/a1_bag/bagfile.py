"""rosbag2 bags with MCAP storage, written and read without ROS.

Writer: a bag directory with `metadata.yaml` and `<name>_0.mcap`, serialized CDR messages written
as received. Chunks are flushed to disk at least every `flush_period` seconds and the metadata is
rewritten then, so a recorder killed with SIGKILL loses at most the last chunk; a clean close
writes the MCAP summary and final metadata, as `ros2 bag record -s mcap` leaves them.

Reader: a complete bag goes through rosbags, which implements rosbag2's storage plugins (mcap and sqlite3), split
files and compression, with its counts checked against the bag's own. rosbags checks each chunk's CRC but trusts an
MCAP file's summary, so an MCAP bag goes to it only when every file ends in a footer whose summary CRC holds.
Anything else (an unfinished file, a damaged summary or chunk) is salvaged here, file by file as metadata.yaml lists
them: every chunk's CRC is checked, a corrupt chunk is skipped and named, the rest is used, and an unfinished file
(no summary, torn last record) is read to its last whole record, with a report of how much was lost.
"""

from __future__ import annotations

import os
import struct
import time
import zlib
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import yaml
from a1_core.typestore import message_definition, typestore
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Message, Schema
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

METADATA = "metadata.yaml"
ROS_DISTRO = "jazzy"  # what rosbag2 stores in metadata.yaml and in the MCAP file's "rosbag2" record


class BagError(ValueError):
    """A bag that cannot be read, with the reason and the fix."""


class BagWriteError(OSError):
    """The disk refused a write (full, a size limit, gone): the bag keeps what was flushed before it."""


INFINITE = {"sec": 9223372036, "nsec": 854775807}  # rmw's "infinite" duration, as rosbag2 writes it


def qos_profile(
    reliable: bool, transient_local: bool, depth: int, keep_all: bool = False, durations: dict | None = None
) -> dict:
    """One complete QoS profile as rosbag2 (Jazzy, metadata version 9) records a publisher's offer."""
    durations = durations or {}
    return {
        "history": "keep_all" if keep_all else "keep_last",
        "depth": int(depth),
        "reliability": "reliable" if reliable else "best_effort",
        "durability": "transient_local" if transient_local else "volatile",
        "deadline": dict(durations.get("deadline", INFINITE)),
        "lifespan": dict(durations.get("lifespan", INFINITE)),
        "liveliness": "automatic",
        "liveliness_lease_duration": dict(durations.get("liveliness_lease_duration", INFINITE)),
        "avoid_ros_namespace_conventions": False,
    }


def _duration_ns(first_ns: int | None, last_ns: int | None) -> int:
    """last - first, or 0 before the first message (the two are set together)."""
    return (last_ns - first_ns) if first_ns is not None and last_ns is not None else 0


@dataclass
class FileInfo:
    """One file of a (split) bag: its name and the log times and count of the messages it holds."""

    path: str
    first_ns: int | None = None
    last_ns: int | None = None
    count: int = 0


@dataclass
class TopicInfo:
    name: str
    type: str
    offered_qos: list[dict] = field(default_factory=list)  # one complete profile per publisher
    type_hash: str = ""  # RIHS01_<sha256>, as rosidl computes it
    count: int = 0


class BagWriter:
    """A rosbag2 MCAP bag that stays readable if the process dies: the open chunk goes to disk once
    `flush_period` seconds have passed on the wall clock *or* on the messages' own log clock (sim time in
    a lockstep run, which may race ahead of the wall clock), or after `flush_messages` messages. With
    `max_bag_duration` (s of log time) or `max_bag_size` (bytes), the bag is split into files
    `<name>_0.mcap`, `<name>_1.mcap`, ..., each a complete MCAP file, all listed in metadata.yaml, as
    `ros2 bag record --max-bag-duration/--max-bag-size` leaves them."""

    def __init__(
        self,
        path: str | Path,
        flush_period: float = 0.5,
        chunk_size: int = 1 << 20,
        flush_messages: int = 0,
        max_bag_duration: float = 0.0,
        max_bag_size: int = 0,
    ) -> None:
        self.path = Path(path)
        if self.path.exists() and any(self.path.iterdir()):
            raise BagError(f"bag folder {self.path} exists and is not empty: choose a new folder")
        self.path.mkdir(parents=True, exist_ok=True)
        self.chunk_size = chunk_size
        self.max_bag_duration_ns = int(max_bag_duration * 1e9)
        self.max_bag_size = int(max_bag_size)
        self.files: list[FileInfo] = []
        self._open_file()
        self.topics: dict[str, TopicInfo] = {}
        self.first_ns: int | None = None
        self.last_ns: int | None = None
        self.flush_period = flush_period
        self.flush_messages = flush_messages
        self._last_flush = time.monotonic()
        self._last_flush_log_ns: int | None = None
        self._since_flush = 0
        self._closed = False
        self._failure: str | None = None  # why the disk refused a write; nothing is written after it
        self._flushed_count = 0  # messages on disk as of the last flush
        self._write_metadata()

    def add_topic(
        self, name: str, type_name: str, offered_qos: list[dict] | None = None, type_hash: str | None = None
    ) -> None:
        """Register a topic. `offered_qos`: each publisher's complete profile (`qos_profile`), as rosbag2
        records them; `type_hash`: the RIHS01 hash the publishers report (computed from the definition
        when not given). The MCAP channel is written with the topic's first message, so the offers may
        still be completed (`update_topic`) once the publishers are discovered."""
        if name in self.topics:
            return
        digest = type_hash or typestore().hash_rihs01(type_name)
        self.topics[name] = TopicInfo(name, type_name, list(offered_qos or []), digest)

    def update_topic(self, name: str, offered_qos: list[dict], type_hash: str | None = None) -> None:
        """The publishers' offers and type hash, known once they are discovered (before the first message)."""
        info = self.topics[name]
        info.offered_qos = list(offered_qos)
        if type_hash:
            info.type_hash = type_hash

    def has_channel(self, name: str) -> bool:
        """Whether the topic has had a message (its publishers' offers are then fixed in the bag)."""
        return self.topics[name].count > 0 if name in self.topics else False

    @property
    def file_name(self) -> str:
        return self.files[-1].path

    def _open_file(self) -> None:
        """Start the next file of the bag (schemas and channels are written again in each, as rosbag2 does)."""
        self.files.append(FileInfo(f"{self.path.name}_{len(self.files)}.mcap"))
        self._stream = open(self.path / self.file_name, "wb")  # noqa: SIM115 - closed in _finish_file()
        self._writer = Writer(self._stream, chunk_size=self.chunk_size, compression=CompressionType.NONE)
        self._writer.start(profile="ros2", library="a1_bag")
        self._stream.flush()  # the new file's magic and header reach the disk before metadata.yaml lists it
        os.fsync(self._stream.fileno())
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}

    def _finish_file(self) -> None:
        """Write the open file's summary and rosbag2's metadata record, and close it."""
        serialized = yaml.safe_dump(self._metadata(), sort_keys=False)
        self._writer.add_metadata("rosbag2", {"serialized_metadata": serialized, "ROS_DISTRO": ROS_DISTRO})
        self._writer.finish()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()

    def _split_due(self, log_time_ns: int) -> bool:
        current = self.files[-1]
        if current.count == 0 or current.first_ns is None:  # no message in the open file yet
            return False
        too_long = self.max_bag_duration_ns and log_time_ns - current.first_ns >= self.max_bag_duration_ns
        return bool(too_long or (self.max_bag_size and self._stream.tell() >= self.max_bag_size))

    def _channel(self, name: str) -> int:
        if name not in self._channels:
            info = self.topics[name]
            if info.type not in self._schemas:
                self._schemas[info.type] = self._writer.register_schema(
                    name=info.type, encoding="ros2msg", data=message_definition(info.type).encode()
                )
            self._channels[name] = self._writer.register_channel(
                topic=name,
                message_encoding="cdr",
                schema_id=self._schemas[info.type],
                metadata={"offered_qos_profiles": _qos_yaml(info.offered_qos), "topic_type_hash": info.type_hash},
            )
        return self._channels[name]

    def write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Append one serialized message (CDR bytes, as received); a refused write is a BagWriteError."""
        with self._disk_errors():
            self._write(topic, data, log_time_ns)

    @contextmanager
    def _disk_errors(self) -> Iterator[None]:
        """Turn the disk's refusal into one BagWriteError and write nothing more, so the flushed part stays
        intact (a later write would only tear it): the files keep every chunk flushed before the error."""
        if self._failure is not None:
            raise BagWriteError(self._failure)
        try:
            yield
        except OSError as err:
            self._failure = (
                f"cannot write the bag {self.path}: {err.strerror or err}; it keeps the {self._flushed_count} "
                "messages flushed before this (the project's bag tools read it as an unfinished bag); "
                "free disk space and record again"
            )
            raise BagWriteError(self._failure) from None

    @property
    def failed(self) -> bool:
        return self._failure is not None

    def _write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        if self._split_due(log_time_ns):
            self._finish_file()
            self._open_file()
            self._write_metadata()
            self._flushed_count = self.message_count  # the finished file is on disk whole
        self._writer.add_message(self._channel(topic), log_time=log_time_ns, data=bytes(data), publish_time=log_time_ns)
        self.topics[topic].count += 1
        current = self.files[-1]
        current.first_ns = log_time_ns if current.first_ns is None else min(current.first_ns, log_time_ns)
        current.last_ns = log_time_ns if current.last_ns is None else max(current.last_ns, log_time_ns)
        current.count += 1
        self.first_ns = log_time_ns if self.first_ns is None else min(self.first_ns, log_time_ns)
        self.last_ns = log_time_ns if self.last_ns is None else max(self.last_ns, log_time_ns)
        self._since_flush += 1
        if self._last_flush_log_ns is None:
            self._last_flush_log_ns = log_time_ns
        if (
            time.monotonic() - self._last_flush >= self.flush_period
            or log_time_ns - self._last_flush_log_ns >= self.flush_period * 1e9
            or (self.flush_messages and self._since_flush >= self.flush_messages)
        ):
            self._flush()

    def flush(self) -> None:
        """Close the open chunk, push it to disk and refresh the metadata."""
        with self._disk_errors():
            self._flush()

    def _flush(self) -> None:
        self._writer.flush()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._write_metadata()
        self._flushed_count = self.message_count
        self._last_flush = time.monotonic()
        self._last_flush_log_ns = self.last_ns
        self._since_flush = 0

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self.topics.values())

    def _write_metadata(self) -> None:
        info = self._metadata()
        tmp = self.path / (METADATA + ".tmp")
        tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False))
        os.replace(tmp, self.path / METADATA)

    def _metadata(self) -> dict:
        """metadata.yaml's content, laid out as rosbag2 (Jazzy, version 9) writes it."""
        start = self.first_ns or 0
        duration = _duration_ns(self.first_ns, self.last_ns)
        info = {
            "version": 9,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": self.message_count,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": t.name,
                        "type": t.type,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": t.offered_qos,
                        "type_description_hash": t.type_hash,
                    },
                    "message_count": t.count,
                }
                for t in self.topics.values()
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [f.path for f in self.files],
            "files": [
                {
                    "path": f.path,
                    "starting_time": {"nanoseconds_since_epoch": f.first_ns or 0},
                    "duration": {"nanoseconds": _duration_ns(f.first_ns, f.last_ns)},
                    "message_count": f.count,
                }
                for f in self.files
            ],
            "custom_data": {"finalised": str(self._closed).lower()},
            "ros_distro": ROS_DISTRO,
        }
        return info

    def close(self) -> None:
        """Write the summaries and the final metadata. After a refused write it writes nothing (the error
        was raised then) and closes the file, which stays an unfinished bag."""
        if self._closed:
            return
        self._closed = True  # before the summary: the metadata stored in it says the bag is finalised
        if self._failure is not None:  # refused earlier (and said so then): nothing more is written
            self._discard_unwritten()
            return
        try:
            with self._disk_errors():
                self._finish_file()  # rosbag2 leaves its metadata inside each MCAP file too (a record "rosbag2")
                self._write_metadata()
        finally:
            if self._failure is not None:
                self._discard_unwritten()

    def _discard_unwritten(self) -> None:
        """Close the file without writing what its buffer still holds: those bytes are what the disk refused,
        and written later (once space is back) they would tear the flushed part's end."""
        with suppress(OSError):
            os.close(self._stream.fileno())
        with suppress(OSError, ValueError):  # its flush now fails on the closed descriptor, and nothing is written
            self._stream.close()


@dataclass
class BagMessage:
    topic: str
    type: str
    log_time_ns: int
    data: bytes
    definition: str = ""  # the type's definition (ros2msg text) the bag stored with it; "" when it stored none


@dataclass
class ReadReport:
    """What a read found: complete (summary present) or salvaged, and what was lost."""

    path: Path
    finalised: bool = True
    # read against listed: rosbags' path counts the topics asked for (equal when nothing is lost), the salvaging
    # reader every message of the files (fewer than listed when something was lost)
    messages: int = 0
    expected: int | None = None
    lost_bytes: int = 0
    corrupt_chunks: int = 0
    warnings: list[str] = field(default_factory=list)
    reader: str = "salvage"  # "rosbags" for a complete bag, "salvage" for this module's own MCAP reader


MCAP_MAGIC = b"\x89MCAP0\r\n"


def bag_files(path: str | Path, report: ReadReport | None = None) -> list[Path]:
    """The MCAP files of a bag, in order: exactly those metadata.yaml lists (split bags included; an extra
    unlisted file is ignored, a listed one that is missing is an error); without metadata.yaml every
    .mcap file in the folder by the time of its first message, with a warning; or the one file given."""
    path = Path(path)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise BagError(f"{path}: no such bag (give a bag folder or an .mcap file)")
    meta = path / METADATA
    if meta.exists():
        listed = _listed_files(meta)
        missing = [name for name in listed if not (path / name).is_file()]
        if missing:
            raise BagError(
                f"{path}: metadata.yaml lists {', '.join(missing)}, which the folder lacks; restore the file "
                "or remove it from metadata.yaml's relative_file_paths and files"
            )
        if listed:
            unlisted = sorted({f.name for f in path.glob("*.mcap")} - set(listed))
            if unlisted and report is not None:
                report.warnings.append(f"ignoring {', '.join(unlisted)}: not listed in metadata.yaml")
            return [path / name for name in listed]
    files = sorted(path.glob("*.mcap"))
    if not files:
        raise BagError(f"{path}: no .mcap file in the bag folder; is it an MCAP bag (ros2 bag record -s mcap)?")
    if report is not None and meta.exists() is False:
        report.warnings.append(
            f"{path} has no metadata.yaml: reading all {len(files)} .mcap files by the time of their first message"
        )
    return sorted(files, key=_first_log_time)


def _qos_yaml(profiles: list[dict]) -> str:
    """Profiles as the YAML text rosbag2 stores in an MCAP channel's metadata ("" for none)."""
    return yaml.safe_dump(profiles, sort_keys=False).rstrip("\n") if profiles else ""


def _listed_files(meta: Path) -> list[str]:
    try:
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
        listed = info.get("relative_file_paths") or [f["path"] for f in info.get("files") or []]
    except (yaml.YAMLError, KeyError, TypeError) as err:
        raise BagError(f"{meta}: unreadable ({type(err).__name__}: {err}); fix or remove metadata.yaml") from None
    if not isinstance(listed, list) or not all(isinstance(name, str) for name in listed):
        raise BagError(f"{meta}: relative_file_paths must list file names; fix or remove metadata.yaml")
    return listed


def _first_log_time(file: Path) -> int:
    """The log time of a file's first message (for ordering files without metadata); unreadable: last."""
    try:
        with open(file, "rb") as stream:
            for record in StreamReader(stream, emit_chunks=False).records:
                if isinstance(record, Message):
                    return record.log_time
    except (McapError, EOFError, ValueError, OSError, struct.error):
        pass
    return 2**63


def bag_topics(path: str | Path) -> set[str]:
    """The topic names a bag holds: from metadata.yaml, else from its files' channel records."""
    path = Path(path)
    meta = path / METADATA if path.is_dir() else None
    if meta is not None and meta.exists():
        try:
            info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
            names = {t["topic_metadata"]["name"] for t in info.get("topics_with_message_count") or []}
        except (yaml.YAMLError, KeyError, TypeError, AttributeError) as err:
            raise BagError(f"{meta}: unreadable ({type(err).__name__}: {err}); fix or remove metadata.yaml") from None
        if names:
            return names
    names = set()
    for file in bag_files(path):
        try:
            with open(file, "rb") as stream:
                for record in StreamReader(stream, emit_chunks=False).records:
                    if isinstance(record, Channel):
                        names.add(record.topic)
        except (McapError, EOFError, ValueError, OSError, struct.error):
            continue  # a torn file: the channels read so far
    return names


def read_messages(path: str | Path, topics: set[str] | None = None) -> tuple[list[BagMessage], ReadReport]:
    """All messages of `topics` (all when None) in log-time order, from every file of the bag.

    A complete bag goes through rosbags, its counts checked against the bag's own: a sqlite3 or compressed bag
    always, an MCAP bag when metadata.yaml says it was finalised and every file's summary CRC holds (rosbags checks
    chunk CRCs but not the summary's). Anything else is read chunk by chunk here (`report.reader` says which):
    every chunk's CRC is checked, a corrupt chunk is skipped with a warning naming the time range it held, and the
    rest of the file is used (channels and schemas defined in a lost chunk come back from the summary, which repeats
    them); unfinished files (no summary, a torn last record) are salvaged; the report says what was lost."""
    report = ReadReport(Path(path))
    info = _bag_info(Path(path))
    if _storage(Path(path), info) == "sqlite3" or _compressed(info):
        return _read_with_rosbags(Path(path), topics, report)
    files = bag_files(path, report)
    if info is not None:
        report.expected = int(info.get("message_count", 0) or 0)
        report.finalised = str((info.get("custom_data") or {}).get("finalised", "true")) == "true"
        if report.finalised and all(_summary_intact(file) for file in files):
            trial = ReadReport(Path(path), warnings=list(report.warnings))  # (an unlisted file, say)
            try:
                return _read_with_rosbags(Path(path), topics, trial)
            except BagError as err:  # a corrupt chunk, counts that disagree: salvaged below, the rest kept
                report.warnings.append(f"rosbags refused the bag ({err}); salvaged chunk by chunk instead")
    out: list[BagMessage] = []
    for file in files:
        out.extend(_read_file(file, topics, report))
    out.sort(key=lambda m: m.log_time_ns)
    return out, report


FOOTER_SIZE = 1 + 8 + 8 + 8 + 4  # opcode, record length, summary start, summary offset start, summary CRC


def _summary_intact(file: Path) -> bool:
    """Whether an MCAP file ends in its footer with a summary whose CRC holds (MCAP spec: over the summary section
    and the footer's fields before the CRC). A file written without CRCs cannot show it, so it counts as not."""
    try:
        size = file.stat().st_size
        with open(file, "rb") as stream:
            if size < 2 * len(MCAP_MAGIC) + FOOTER_SIZE:
                return False
            stream.seek(size - len(MCAP_MAGIC) - FOOTER_SIZE)
            footer = stream.read(FOOTER_SIZE)
            if stream.read(len(MCAP_MAGIC)) != MCAP_MAGIC or footer[0] != 0x02:
                return False
            summary_start, _, crc = struct.unpack("<QQI", footer[9:])
            if summary_start == 0 or crc == 0 or summary_start > size:
                return False
            stream.seek(summary_start)
            covered = stream.read(size - len(MCAP_MAGIC) - 4 - summary_start)
    except OSError:
        return False
    return zlib.crc32(covered) == crc


def _bag_info(path: Path) -> dict | None:
    """metadata.yaml's rosbag2_bagfile_information, when the bag is a folder that has one."""
    meta = path / METADATA
    if not path.is_dir() or not meta.exists():
        return None
    try:
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
    except (yaml.YAMLError, KeyError, TypeError) as err:
        raise BagError(f"{meta}: unreadable ({type(err).__name__}: {err}); fix or remove metadata.yaml") from None
    return info if isinstance(info, dict) else None


def _compressed(info: dict | None) -> bool:
    """Whether rosbag2 compressed the bag (by file or by message), which only rosbags reads here."""
    return bool(info and str(info.get("compression_mode", "") or "").strip().lower() not in ("", "none"))


def _storage(path: Path, info: dict | None) -> str:
    """The bag's storage plugin, from its metadata.yaml (`info`); without one, by the file's suffix."""
    if info is None:
        return "sqlite3" if path.suffix == ".db3" else "mcap"
    return str(info.get("storage_identifier", "mcap"))


def _read_with_rosbags(path: Path, topics: set[str] | None, report: ReadReport) -> tuple[list[BagMessage], ReadReport]:
    """A bag through rosbags, which implements rosbag2's storage plugins (mcap and sqlite3), split files and
    compression. Each topic's messages read must be as many as the bag lists, or the read is refused: a damaged
    summary can make rosbags return fewer without an error, and a compressed bag cannot be salvaged here."""
    from collections import Counter

    from rosbags.highlevel import AnyReader

    folder = path if path.is_dir() else path.parent
    report.reader = "rosbags"
    try:
        with AnyReader([folder], default_typestore=typestore()) as reader:
            connections = [c for c in reader.connections if topics is None or c.topic in topics]
            if not connections:  # (rosbags reads an empty selection as no selection)
                return [], report
            read: Counter = Counter()
            out = []
            for c, t, raw in reader.messages(connections):
                read[c.id] += 1
                out.append(BagMessage(c.topic, c.msgtype, t, bytes(raw), _stored_definition(c)))
            listed = {c.id: c.msgcount for c in reader.connections}
    except Exception as err:  # noqa: BLE001 - rosbags raises many types for a damaged file: one line for all
        raise BagError(f"{path}: cannot read the bag ({type(err).__name__}: {err})") from None
    short = [f"{c.topic} {read[c.id]} of {listed[c.id]}" for c in connections if read[c.id] != listed[c.id]]
    if short:
        raise BagError(
            f"{path}: read fewer or more messages than the bag lists ({'; '.join(short)}): its files may be "
            "damaged; for a compressed bag, decompress it (ros2 bag decompress) and read that, which salvages"
        )
    report.messages = len(out)  # of the topics read, as many as the bag lists for them (checked above)
    report.expected = sum(listed[c.id] for c in connections)
    out.sort(key=lambda m: m.log_time_ns)
    return out, report


def _read_file(file: Path, topics: set[str] | None, report: ReadReport) -> list[BagMessage]:
    with open(file, "rb") as stream:
        head = stream.read(len(MCAP_MAGIC))
        if len(head) < len(MCAP_MAGIC) and MCAP_MAGIC.startswith(head):  # a split file begun as the writer died
            report.finalised = False
            report.warnings.append(f"{file.name} is empty or torn before its header; no messages in it")
            return []
        if head != MCAP_MAGIC:
            raise BagError(
                f"{file}: not an MCAP file (it starts with {head[:8]!r}); record bags with ros2 bag record -s mcap "
                "or a1-stack --record"
            )
        stream.seek(0)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    raw: list[Message] = []
    size = file.stat().st_size
    with open(file, "rb") as stream:
        reader = StreamReader(stream, skip_magic=False, emit_chunks=True)
        try:
            saw_footer = False
            for record in reader.records:
                if isinstance(record, Chunk):
                    try:
                        inner = breakup_chunk(record, validate_crc=True)
                    except (CRCValidationError, McapError, EOFError, ValueError, struct.error) as err:
                        start, stop = record.message_start_time, record.message_end_time
                        report.corrupt_chunks += 1
                        report.warnings.append(
                            f"{file.name}: skipped a corrupt chunk ({type(err).__name__}) holding the messages "
                            f"logged from {start / 1e9:.3f} s to {stop / 1e9:.3f} s ({(stop - start) / 1e9:.3f} s lost)"
                        )
                        continue
                    for item in inner:
                        _collect(item, schemas, channels, raw)
                elif type(record).__name__ == "Footer":
                    saw_footer = True
                else:
                    _collect(record, schemas, channels, raw)
            if not saw_footer:
                raise McapError("file ends without a footer")
        except (McapError, EOFError, ValueError, OSError, struct.error) as err:  # a torn last record
            report.finalised = False
            report.lost_bytes += max(size - stream.tell(), 0)
            report.warnings.append(
                f"{file.name} is unfinished ({type(err).__name__}: {err or 'truncated'}); "
                f"salvaged {len(raw)} complete messages" + (f" of {report.expected} listed" if report.expected else "")
            )
    out: list[BagMessage] = []
    orphans = 0
    types = {  # each schema's type name and stored definition, decoded once (one text object per schema)
        key: (schema.name, schema.data.decode(errors="replace") if schema.encoding == "ros2msg" else "")
        for key, schema in schemas.items()
    }
    for record in raw:
        channel = channels.get(record.channel_id)
        if channel is None:
            orphans += 1
            continue
        report.messages += 1
        if topics is None or channel.topic in topics:
            name, definition = types.get(channel.schema_id, ("", ""))
            out.append(BagMessage(channel.topic, name, record.log_time, record.data, definition))
    if orphans:
        report.warnings.append(f"{file.name}: {orphans} messages of channels whose definition was lost are skipped")
    return out


def _collect(record, schemas: dict[int, Schema], channels: dict[int, Channel], raw: list[Message]) -> None:
    if isinstance(record, Schema):
        schemas[record.id] = record
    elif isinstance(record, Channel):
        channels[record.id] = record
    elif isinstance(record, Message):
        raw.append(record)


def _stored_definition(connection) -> str:
    """The ros2msg text a sqlite3 bag stored for a connection's type ("" when it stored none or another format)."""
    msgdef = getattr(connection, "msgdef", None)
    return str(msgdef.data) if msgdef is not None and getattr(msgdef.format, "name", "") == "MSG" else ""


@lru_cache(maxsize=64)
def _store_for(type_name: str, definition: str):
    """The typestore that decodes `type_name` as `definition` describes it: the installed one when the two
    definitions agree (same RIHS01 hash), else one built from the bag's own text, so a bag recorded with an
    older definition of a type decodes as it was written instead of being misread with the new layout (and a type
    not installed here decodes too)."""
    current = typestore()
    if not definition:
        return current
    try:
        stored = get_typestore(Stores.EMPTY)  # the stored text carries every type it depends on
        stored.register(get_types_from_msg(definition, type_name))
        if type_name in current.fielddefs and stored.hash_rihs01(type_name) == current.hash_rihs01(type_name):
            return current
    except Exception as err:  # noqa: BLE001 - the parser's and the store's errors alike
        raise BagError(f"cannot read the definition of {type_name} stored in the bag ({err})") from None
    return stored


def definition_changed(message: BagMessage) -> bool:
    """Whether the bag stored another definition of the message's type than the installed one (its bytes then
    follow that layout: decode them with `deserialize`, never publish them as the installed type)."""
    return _store_for(message.type, message.definition) is not typestore()


def deserialize(message: BagMessage):
    """Decode CDR bytes by the definition the bag stored with them (the installed one when they agree);
    trailing padding (rclpy's serialize_message leaves some) is ignored."""
    data = message.data
    if len(data) < 4 or bytes(data[:2]) not in {b"\x00\x00", b"\x00\x01"}:
        raise BagError(f"{message.topic}: message at {message.log_time_ns} ns is not CDR-encoded")
    try:
        store = _store_for(message.type, message.definition)
    except BagError as err:
        raise BagError(f"{message.topic}: {err}") from None
    try:
        msgdef = store.get_msgdef(message.type)
    except KeyError:
        raise BagError(
            f"{message.topic}: the bag names its type {message.type!r}, which is neither installed nor defined in it"
        ) from None
    func = msgdef.deserialize_cdr_le if data[1] else msgdef.deserialize_cdr_be
    try:
        return func(data[4:], 0, msgdef.cls, store)[0]
    except Exception as err:  # noqa: BLE001 - struct, unicode, value and index errors of the decoder
        raise BagError(
            f"{message.topic}: cannot decode a message as {message.type} ({err}); wrong message type in the bag, or "
            "a bag whose stored definition of the type does not match its bytes?"
        ) from None
