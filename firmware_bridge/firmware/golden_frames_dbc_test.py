#!/usr/bin/python3
"""The golden frame vectors (golden_frames.txt) through the DBC (../swath_base.dbc) by canmatrix,
an implementation independent of both codecs:

  golden_frames_dbc_test.py golden_frames.txt swath_base.dbc

- every frame's id, name and dlc are the DBC's, and canmatrix's decode of its bytes gives the
  physical value written beside every signal (every signal but CRC is written);
- every CRC byte is recomputed here from the protocol's definition (CRC-8 SAE J1850 over the
  data id and bytes 1..dlc-1): right for each frame to accept and for each reject other than
  reject=crc, wrong for each reject=crc;
- a reject=wrong_dlc frame has a dlc the DBC does not give its message; a reject=counter_range or
  bad_value frame has a bit set that no signal covers or a signal outside its DBC range.
canmatrix missing (python3-canmatrix, in scripts/install-deps) is a failure. Exit 0 = all hold.
"""
import sys


def crc8_j1850(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def parse(path):
    vectors = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            frame, _, meaning = line.partition("|")
            tok = frame.split()
            can_id, dlc = int(tok[0], 16), int(tok[1])
            data = bytes(int(b, 16) for b in tok[2:])
            words = meaning.split()
            fields = dict(w.split("=", 1) for w in words[1:])
            if len(data) != dlc:
                raise SystemExit(f"{path}:{n}: {len(data)} data bytes for dlc {dlc}")
            vectors.append((n, can_id, data, words[0], fields))
    return vectors


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: golden_frames_dbc_test.py golden_frames.txt swath_base.dbc")
    try:
        import canmatrix
        import canmatrix.formats
    except ImportError:
        raise SystemExit("canmatrix not importable: install python3-canmatrix (scripts/install-deps)")
    assert crc8_j1850(b"123456789") == 0x4B
    db = canmatrix.formats.loadp_flat(sys.argv[2])
    failures = []
    accepted = rejected = 0
    for n, can_id, data, message, fields in parse(sys.argv[1]):
        where = f"golden_frames.txt:{n} {message}"
        frame = db.frame_by_id(canmatrix.ArbitrationId(can_id))
        if frame is None or frame.name != message:
            failures.append(f"{where}: id 0x{can_id:03X} is not {message} in the DBC")
            continue
        crc_ok = crc8_j1850(bytes([can_id & 0xFF, can_id >> 8]) + data[1:]) == data[0]
        reject = fields.pop("reject", None)
        if reject is None:
            accepted += 1
            if not crc_ok:
                failures.append(f"{where}: CRC byte 0x{data[0]:02X} is wrong")
            if len(data) != frame.size:
                failures.append(f"{where}: dlc {len(data)}, the DBC says {frame.size}")
                continue
            decoded = frame.decode(data)
            names = {s.name for s in frame.signals} - {"CRC"}
            if set(fields) != names:
                failures.append(f"{where}: fields {sorted(fields)} are not the DBC's signals {sorted(names)}")
            for name, text in fields.items():
                if name not in decoded:
                    continue
                got = float(decoded[name].phys_value)
                if abs(got - float(text)) > 1e-9:
                    failures.append(f"{where}: {name} = {text}, canmatrix decodes {got}")
            continue
        rejected += 1
        if reject == "crc":
            if crc_ok:
                failures.append(f"{where}: marked reject=crc but its CRC is right")
            continue
        if not crc_ok:
            failures.append(f"{where}: marked reject={reject} but its CRC is wrong too")
        if reject == "wrong_dlc":
            if len(data) == frame.size:
                failures.append(f"{where}: marked reject=wrong_dlc with the DBC's dlc {frame.size}")
            continue
        covered = 0
        out_of_range = []
        for s in frame.signals:
            covered |= ((1 << int(s.size)) - 1) << int(s.start_bit)
        value = int.from_bytes(data, "little")
        decoded = frame.decode(data)
        for s in frame.signals:
            phys = float(decoded[s.name].phys_value)
            if phys < float(s.min) - 1e-9 or phys > float(s.max) + 1e-9:
                out_of_range.append(s.name)
        if not (value & ~covered) and not out_of_range:
            failures.append(f"{where}: marked reject={reject} but every signal is in its DBC range")
    for f in failures:
        print(f, file=sys.stderr)
    print(f"golden_frames_dbc_test: {accepted} accepted, {rejected} refused, {len(failures)} failures")
    if accepted != 19 or rejected != 10:
        print("golden_frames_dbc_test: expected 19 frames to accept and 10 to refuse", file=sys.stderr)
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
