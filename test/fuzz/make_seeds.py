#!/usr/bin/python3
"""Seeds for the recording and message fuzz targets, cut from a recording.

  make_seeds.py RECORDING.amcrec CORPUS_DIR

RECORDING is what `amc-monitor record` wrote while the system ran (the
committed seeds come from a two-host demo, so gain schedules travel over DDS,
with amc-ctl push, goal and mode commands during it). Written to
CORPUS_DIR/recording_amcrec/:
  <topic>.amcrec   the first three samples of each topic
  mixed.amcrec     consecutive samples of every topic, about 24 kB of them
  operator.amcrec  the recorded push and mode command, and task commands and
                   a model estimate built here (amc-ctl's and the
                   estimator's are rarely caught: they are sent once, early)
The MCAP seeds are these files converted by `amc-monitor convert`.
"""
import os
import struct
import sys

MAGIC = b"AMCREC\r\n"


def read(path):
    data = open(path, "rb").read()
    if data[:8] != MAGIC:
        sys.exit(f"{path}: not an AMC recording")
    pos, records = 16, []
    while pos < len(data):
        (t,) = struct.unpack_from("<Q", data, pos)
        (n,) = struct.unpack_from("<H", data, pos + 8)
        topic = data[pos + 10 : pos + 10 + n].decode()
        (length,) = struct.unpack_from("<I", data, pos + 10 + n)
        payload = data[pos + 14 + n : pos + 14 + n + length]
        records.append((t, topic, payload))
        pos += 14 + n + length
    return records


def write(path, records):
    with open(path, "wb") as f:
        f.write(MAGIC + struct.pack("<II", 1, 0))
        for t, topic, payload in records:
            name = topic.encode()
            f.write(struct.pack("<QH", t, len(name)) + name + struct.pack("<I", len(payload)) + payload)


class Cdr:
    """Little-endian CDR as Fast CDR writes it: aligned to the size of each
    primitive, counted from after the 4-byte encapsulation header."""

    def __init__(self):
        self.body = b""

    def align(self, n):
        self.body += b"\0" * (-len(self.body) % n)

    def u32(self, v):
        self.align(4)
        self.body += struct.pack("<I", v)

    def u64(self, v):
        self.align(8)
        self.body += struct.pack("<Q", v)

    def f64(self, v):
        self.align(8)
        self.body += struct.pack("<d", v)

    def string(self, s):
        b = s.encode() + b"\0"
        self.u32(len(b))
        self.body += b

    def doubles(self, values):
        self.u32(len(values))
        for v in values:
            self.f64(v)

    def header(self, robot, stamp_ns, seq):
        self.string(robot)
        self.u64(stamp_ns)
        self.u64(seq)

    def bytes(self):
        return b"\x00\x01\x00\x00" + self.body


def task_command(stamp_ns, request_id, kind, task_file, goal):
    c = Cdr()
    c.header("rezero", stamp_ns, request_id)
    c.u64(request_id)
    c.u32(kind)  # TASK_LOAD_FILE 0, TASK_SET_GOAL 1
    c.string(task_file)
    c.doubles(goal)
    return c.bytes()


def model_estimate(stamp_ns):
    c = Cdr()
    c.header("rezero", stamp_ns, 1)
    c.u64(1)  # version
    names = ["body_com_offset_x", "body_com_offset_y", "body_mass"]
    c.u32(len(names))
    for n in names:
        c.string(n)
    c.doubles([0.008, -0.002, 9.1])
    c.doubles([0.0004, 0.0004, 0.05])
    c.u32(2000)
    c.f64(0.011)
    c.f64(0.013)
    return c.bytes()


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    records = read(sys.argv[1])
    out = os.path.join(sys.argv[2], "recording_amcrec")
    os.makedirs(out, exist_ok=True)
    topics = sorted({r[1] for r in records})
    for topic in topics:
        write(os.path.join(out, topic.replace("/", "_") + ".amcrec"), [r for r in records if r[1] == topic][:3])
    # From the first gain schedule on, until 24 kB.
    start = next(i for i, r in enumerate(records) if r[1] == "mpc/gain_schedule")
    mixed, size = [], 0
    for r in records[start:]:
        if size + len(r[2]) > 24000:
            break
        mixed.append(r)
        size += len(r[2]) + 14 + len(r[1])
    write(os.path.join(out, "mixed.amcrec"), mixed)
    t = records[start][0]
    operator = [r for r in records if r[1] in ("sim/push", "mode_command")]
    operator += [
        (t, "supervisor/task_command", task_command(t, 7, 1, "", [0.3, -0.2])),
        (t + 1000000, "supervisor/task_command", task_command(t + 1000000, 8, 0, "config/tasks/goal_profile.toml", [])),
        (t + 2000000, "estimator/model_estimate", model_estimate(t + 2000000)),
    ]
    write(os.path.join(out, "operator.amcrec"), operator)
    print(f"{len(topics) + 2} seeds in {out}")


main()
