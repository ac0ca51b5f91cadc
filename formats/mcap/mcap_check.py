#!/usr/bin/env python3
"""An MCAP reader independent of swath's C++ one, written from the MCAP specification
(https://mcap.dev/spec) with Python's standard library only (CRC-32 from zlib).

It reads a file twice, as the MCAP tools do:
  * streaming: every record from the leading to the trailing magic, chunks opened and their
    uncompressed CRC checked, the data-section CRC checked at DataEnd;
  * indexed: footer -> summary (its CRC checked) -> chunk indexes -> message indexes -> each
    message decoded at its indexed offset, and its log time compared with the index entry.
It prints one JSON object with what it found; any violation of the specification exits 2 with
one line saying where.

    python3 mcap_check.py FILE.mcap
"""
import json
import struct
import sys
import zlib

MAGIC = b"\x89MCAP0\r\n"
HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
MESSAGE_INDEX, CHUNK_INDEX, STATISTICS, SUMMARY_OFFSET, DATA_END = 0x07, 0x08, 0x0B, 0x0E, 0x0F


class McapError(Exception):
    pass


class Cursor:
    """Little-endian field reader over one record's body; running past the end is an error."""

    def __init__(self, data, where):
        self.data, self.pos, self.where = data, 0, where

    def take(self, n):
        if self.pos + n > len(self.data):
            raise McapError(f"{self.where}: field needs {n} bytes, {len(self.data) - self.pos} left")
        out = self.data[self.pos:self.pos + n]
        self.pos += n
        return out

    def u8(self):
        return self.take(1)[0]

    def u16(self):
        return struct.unpack("<H", self.take(2))[0]

    def u32(self):
        return struct.unpack("<I", self.take(4))[0]

    def u64(self):
        return struct.unpack("<Q", self.take(8))[0]

    def string(self):
        return self.take(self.u32()).decode("utf-8")

    def rest(self):
        return self.take(len(self.data) - self.pos)

    def sized(self, width):
        n = self.u32() if width == 4 else self.u64()
        return Cursor(self.take(n), self.where)

    def done(self):
        return self.pos >= len(self.data)


def records(data, start, end, where):
    """Yields (offset, opcode, body) for the records in data[start:end]."""
    at = start
    while at < end:
        if at + 9 > end:
            raise McapError(f"{where}: record header at byte {at} runs past byte {end}")
        op, length = struct.unpack_from("<BQ", data, at)
        if at + 9 + length > end:
            raise McapError(f"{where}: record (opcode 0x{op:02x}) at byte {at} of length {length} "
                            f"runs past byte {end}")
        yield at, op, data[at + 9:at + 9 + length]
        at += 9 + length


def parse_message(body, where):
    c = Cursor(body, where)
    return {"channel": c.u16(), "sequence": c.u32(), "log_time": c.u64(),
            "publish_time": c.u64(), "data": c.rest()}


def parse_chunk(body, where):
    c = Cursor(body, where)
    chunk = {"start": c.u64(), "end": c.u64(), "uncompressed_size": c.u64(), "crc": c.u32(),
             "compression": c.string()}
    chunk["records"] = c.take(c.u64())
    if chunk["compression"] != "":
        raise McapError(f"{where}: compression '{chunk['compression']}' is not supported here")
    if len(chunk["records"]) != chunk["uncompressed_size"]:
        raise McapError(f"{where}: uncompressed_size {chunk['uncompressed_size']} but "
                        f"{len(chunk['records'])} bytes of records")
    if chunk["crc"] != 0 and zlib.crc32(chunk["records"]) != chunk["crc"]:
        raise McapError(f"{where}: chunk CRC 0x{chunk['crc']:08x} does not match its records")
    return chunk


class StreamResult:
    def __init__(self):
        self.channels, self.counts, self.messages = {}, {}, []
        self.first_data, self.data_end_at = None, None


def on_content_record(op, body, where, out):
    """Channel and Message records, at top level or inside a chunk."""
    if op == CHANNEL:
        c = Cursor(body, where)
        cid, _schema = c.u16(), c.u16()
        out.channels[cid] = c.string()
    elif op == MESSAGE:
        m = parse_message(body, where)
        if m["channel"] not in out.channels:
            raise McapError(f"{where}: message on channel {m['channel']} before its Channel record")
        topic = out.channels[m["channel"]]
        out.counts[topic] = out.counts.get(topic, 0) + 1
        out.messages.append(m["log_time"])
        if out.first_data is None:
            out.first_data = m["data"].decode("utf-8")


def read_streaming(data):
    out = StreamResult()
    for at, op, body in records(data, len(MAGIC), len(data) - len(MAGIC), "stream"):
        where = f"record at byte {at}"
        if at == len(MAGIC) and op != HEADER:
            raise McapError(f"{where}: the first record is opcode 0x{op:02x}, not a Header")
        if op == CHUNK:
            chunk = parse_chunk(body, where)
            recs = chunk["records"]
            for inner_at, inner_op, inner in records(recs, 0, len(recs), f"chunk at byte {at}"):
                on_content_record(inner_op, inner, f"chunk at byte {at}, record {inner_at}", out)
        elif op == DATA_END:
            crc = Cursor(body, where).u32()
            if crc != 0 and zlib.crc32(data[:at]) != crc:
                raise McapError(f"{where}: data section CRC 0x{crc:08x} does not match")
            out.data_end_at = at
        else:
            on_content_record(op, body, where, out)
    if out.data_end_at is None:
        raise McapError("stream: no DataEnd record")
    return out


def read_footer(data):
    foot_at = len(data) - len(MAGIC) - 29
    if foot_at < len(MAGIC) or data[foot_at] != FOOTER:
        raise McapError(f"no Footer record at byte {foot_at}")
    c = Cursor(data[foot_at + 9:foot_at + 29], "footer")
    summary_start, summary_offset_start, crc = c.u64(), c.u64(), c.u32()
    if summary_start == 0:
        raise McapError("footer: the file has no summary section")
    if crc != 0 and zlib.crc32(data[summary_start:foot_at + 25]) != crc:
        raise McapError(f"footer: summary CRC 0x{crc:08x} does not match")
    return summary_start, summary_offset_start, foot_at


def parse_chunk_index(body, where):
    c = Cursor(body, where)
    idx = {"start": c.u64(), "end": c.u64(), "offset": c.u64(), "length": c.u64()}
    offsets = c.sized(4)
    idx["message_index_offsets"] = {}
    while not offsets.done():
        cid = offsets.u16()
        idx["message_index_offsets"][cid] = offsets.u64()
    idx["message_index_length"] = c.u64()
    idx["compression"], idx["compressed_size"], idx["uncompressed_size"] = c.string(), c.u64(), c.u64()
    return idx


def parse_statistics(body, where):
    c = Cursor(body, where)
    return {"message_count": c.u64(), "schema_count": c.u16(), "channel_count": c.u32(),
            "attachment_count": c.u32(), "metadata_count": c.u32(), "chunk_count": c.u32()}


def read_summary(data, summary_start, foot_at):
    chunk_indexes, statistics, channels = [], None, {}
    end = foot_at
    for at, op, body in records(data, summary_start, end, "summary"):
        where = f"summary record at byte {at}"
        if op == CHUNK_INDEX:
            chunk_indexes.append(parse_chunk_index(body, where))
        elif op == STATISTICS:
            statistics = parse_statistics(body, where)
        elif op == CHANNEL:
            c = Cursor(body, where)
            cid, _schema = c.u16(), c.u16()
            channels[cid] = c.string()
    return chunk_indexes, statistics, channels


def messages_of_chunk(data, idx):
    """Decodes every message of one chunk through its message indexes."""
    at = idx["offset"]
    where = f"chunk at byte {at}"
    if at + 9 > len(data) or data[at] != CHUNK:
        raise McapError(f"chunk index points at byte {at}, which is not a Chunk record")
    length = struct.unpack_from("<Q", data, at + 1)[0]
    if 9 + length != idx["length"]:
        raise McapError(f"{where}: chunk index says {idx['length']} bytes, the record has {9 + length}")
    chunk = parse_chunk(data[at + 9:at + 9 + length], where)
    found = []
    for cid, index_at in idx["message_index_offsets"].items():
        head = next(records(data, index_at, len(data), f"message index at byte {index_at}"), None)
        if head is None or head[1] != MESSAGE_INDEX:
            raise McapError(f"message index offset {index_at} is not a MessageIndex record")
        c = Cursor(head[2], f"message index at byte {index_at}")
        if c.u16() != cid:
            raise McapError(f"message index at byte {index_at} is for another channel than {cid}")
        entries = c.sized(4)
        while not entries.done():
            log_time, offset = entries.u64(), entries.u64()
            rec = next(records(chunk["records"], offset, len(chunk["records"]), where), None)
            if rec is None or rec[1] != MESSAGE:
                raise McapError(f"{where}: indexed offset {offset} is not a Message record")
            m = parse_message(rec[2], where)
            if m["log_time"] != log_time or m["channel"] != cid:
                raise McapError(f"{where}: message at offset {offset} does not match its index entry")
            if not idx["start"] <= log_time <= idx["end"]:
                raise McapError(f"{where}: message time {log_time} outside the chunk's "
                                f"[{idx['start']}, {idx['end']}]")
            found.append(log_time)
    return found


def check(path):
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 2 * len(MAGIC) + 29 or data[:8] != MAGIC or data[-8:] != MAGIC:
        raise McapError(f"{path}: not an MCAP file (magic missing or {len(data)} bytes is too short)")
    stream = read_streaming(data)
    summary_start, _summary_offset_start, foot_at = read_footer(data)
    chunk_indexes, statistics, _channels = read_summary(data, summary_start, foot_at)
    indexed = []
    for idx in sorted(chunk_indexes, key=lambda i: i["start"]):
        indexed.extend(sorted(messages_of_chunk(data, idx)))
    return {
        "streamed": len(stream.messages),
        "indexed": len(indexed),
        "ordered": all(a <= b for a, b in zip(indexed, indexed[1:])),
        "counts": stream.counts,
        "firstData": stream.first_data,
        "chunks": len(chunk_indexes),
        "statistics_messages": statistics["message_count"] if statistics else -1,
    }


def main(argv):
    if len(argv) != 2:
        print("usage: mcap_check.py FILE.mcap", file=sys.stderr)
        return 2
    try:
        print(json.dumps(check(argv[1])))
    except (McapError, OSError, UnicodeDecodeError) as e:
        print(f"mcap_check: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
