"""Writes the seed corpus of ca_message_fuzz: typical CA 4.13 sessions as libca sends them.

Run from the repository root: /usr/bin/python3 epics/fuzz/make_corpus.py (files are checked in).
Byte 0 of each seed is the fuzz mode (see ca_message_fuzz.cpp); the rest is the client's bytes.
"""
import os
import struct

OUT = os.path.join(os.path.dirname(__file__), "corpus")


def msg(cmd, dt=0, count=0, p1=0, p2=0, payload=b"", extended=False):
    payload += b"\0" * (-len(payload) % 8)
    if extended or len(payload) >= 0xFFFF or count >= 0xFFFF:
        return struct.pack(">HHHHIIII", cmd, 0xFFFF, dt, 0, p1, p2, len(payload), count) + payload
    return struct.pack(">HHHHII", cmd, len(payload), dt, count, p1, p2) + payload


def name(s):
    return s.encode() + b"\0"


hello = msg(0, 0, 13) + msg(20, payload=name("user")) + msg(21, payload=name("h"))
seeds = {
    "udp_search": b"\x01" + msg(0, 1, 13, 7) + msg(6, 5, 13, 1, 1, name("D")) + msg(6, 5, 13, 2, 2, name("X")),
    "create_read_all_types": b"\x00" + hello + b"".join(
        msg(18, 0, 0, cid, 13, name(n)) for cid, n in enumerate(["D", "F", "L", "S", "C", "E", "T", "D.VAL"], 1))
    + b"".join(msg(15, t, 0, sid, 100 + t) for sid in range(1, 9) for t in range(0, 39)),
    "monitor_cycle": b"\x00" + hello + msg(18, 0, 0, 1, 13, name("D"))
    + msg(1, 20, 1, 1, 5, struct.pack(">fffHH", 0, 0, 0, 5, 0)) + msg(8) + msg(9)
    + msg(2, 20, 1, 1, 5) + msg(12, 0, 0, 1, 1),
    "writes": b"\x00" + hello + msg(18, 0, 0, 1, 13, name("D")) + msg(18, 0, 0, 2, 13, name("E"))
    + msg(18, 0, 0, 3, 13, name("T")) + msg(18, 0, 0, 4, 13, name("RO")) + msg(18, 0, 0, 5, 13, name("P"))
    + msg(19, 6, 1, 1, 1, struct.pack(">d", 2.5)) + msg(19, 0, 1, 1, 2, name("3.5"))
    + msg(4, 0, 1, 2, 3, name("On")) + msg(19, 6, 1, 3, 4, struct.pack(">d", 1))
    + msg(19, 6, 1, 4, 5, struct.pack(">d", 1)) + msg(4, 6, 1, 4, 6, struct.pack(">d", 1))
    + msg(19, 6, 1, 5, 7, struct.pack(">d", 9)) + msg(19, 6, 1, 5, 8, struct.pack(">d", 10)),
    "extended_array": b"\x00" + hello + msg(18, 0, 0, 1, 13, name("S"))
    + msg(19, 1, 64, 1, 1, struct.pack(">64h", *range(64)), extended=True) + msg(15, 1, 0, 1, 2),
    "chunked_echo_search": b"\x06" + hello + msg(23) + msg(10) + msg(6, 10, 13, 9, 9, name("NOPE"))
    + msg(6, 5, 13, 8, 8, name("L")),
    "errors": b"\x00" + hello + msg(15, 6, 1, 77, 1) + msg(2, 6, 1, 1, 99) + msg(12, 0, 0, 5, 5) + msg(55),
}
os.makedirs(OUT, exist_ok=True)
for k, v in seeds.items():
    with open(os.path.join(OUT, k), "wb") as f:
        f.write(v)
print(f"{len(seeds)} seeds in {OUT}")
