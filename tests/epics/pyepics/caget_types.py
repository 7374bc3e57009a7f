"""pyepics (an independent libca client) reads every native type and DBR form from alignd's server.

Run by tests/epics/server/pyepics_test.cpp with EPICS_CA_ADDR_LIST pointing at the test server.
Exits non-zero with a message on the first mismatch.
"""
import sys

import epics
from epics import ca, dbr


def check(what, got, want):
    if got != want:
        sys.exit(f"FAIL {what}: got {got!r}, want {want!r}")
    print(f"ok   {what}: {got!r}")


def close(what, got, want, tol=1e-6):
    if got is None or abs(got - want) > tol:
        sys.exit(f"FAIL {what}: got {got!r}, want {want!r}")
    print(f"ok   {what}: {got!r}")


T = 5.0
close("double", epics.caget("T:DOUBLE", timeout=T), 3.14159)
close("double as .VAL", epics.caget("T:DOUBLE.VAL", timeout=T), 3.14159)
close("float", epics.caget("T:FLOAT", timeout=T), 2.5)
check("long", epics.caget("T:LONG", timeout=T), -42)
check("short", epics.caget("T:SHORT", timeout=T), 7)
check("char", epics.caget("T:CHAR", timeout=T), 200)
check("enum index", epics.caget("T:ENUM", timeout=T), 1)
check("enum as string", epics.caget("T:ENUM", as_string=True, timeout=T), "On")
check("string", epics.caget("T:STRING", timeout=T), "hello")
check("double as string (precision 3)", epics.caget("T:DOUBLE", as_string=True, timeout=T), "3.142")

# Control metadata through DBR_CTRL, and TIME forms with their stamp.
pv = epics.PV("T:DOUBLE", form="ctrl")
pv.wait_for_connection(T)
pv.get(timeout=T)
ctl = pv.get_ctrlvars(timeout=T)
check("units", ctl["units"], "mm")
check("precision", ctl["precision"], 3)
close("upper_disp_limit", ctl["upper_disp_limit"], 10)
close("lower_ctrl_limit", ctl["lower_ctrl_limit"], -5)
close("upper_alarm_limit", ctl["upper_alarm_limit"], 9)
close("lower_warning_limit", ctl["lower_warning_limit"], -8)
tpv = epics.PV("T:LONG", form="time")
tpv.wait_for_connection(T)
tpv.get(timeout=T)
if not tpv.timestamp or tpv.timestamp < 1.6e9:
    sys.exit(f"FAIL time stamp: {tpv.timestamp!r}")
print("ok   time stamp", tpv.timestamp)
epv = epics.PV("T:ENUM", form="ctrl")
epv.wait_for_connection(T)
epv.get(timeout=T)
check("enum strings", list(epv.enum_strs), ["Off", "On", "Auto"])

# Every DBR type ca.get can ask for, on a double PV and on the enum PV.
chid = ca.create_channel("T:DOUBLE", auto_cb=False)
ca.connect_channel(chid, timeout=T)
for ftype in (dbr.STRING, dbr.INT, dbr.FLOAT, dbr.ENUM, dbr.CHAR, dbr.LONG, dbr.DOUBLE):
    for form in ("native", "time", "ctrl"):
        v = ca.get(chid, ftype=ftype + {"native": 0, "time": dbr.TIME_STRING, "ctrl": dbr.CTRL_STRING}[form],
                   timeout=T)
        want = {dbr.STRING: "3.142", dbr.INT: 3, dbr.FLOAT: 3.14159, dbr.ENUM: 3, dbr.CHAR: 3, dbr.LONG: 3,
                dbr.DOUBLE: 3.14159}[ftype]
        if isinstance(want, float):
            close(f"T:DOUBLE as type {ftype} {form}", float(v), want, 1e-5)
        else:
            check(f"T:DOUBLE as type {ftype} {form}", v, want)

# Arrays of each type (count 0: the current count for the double waveform).
import numpy as np

check("double waveform (dynamic size)", list(epics.caget("T:WAVE:DOUBLE", timeout=T)), [0, 1.5, 2, 3, 4])
check("float waveform", list(epics.caget("T:WAVE:FLOAT", timeout=T)), [1, 2, 3, 4, 5, 6, 7, 8])
check("long waveform", list(epics.caget("T:WAVE:LONG", timeout=T)), [-1, 2, -3, 4, -5, 6])
check("short waveform", list(epics.caget("T:WAVE:SHORT", timeout=T)), [-7, 8, -9, 10])
check("char waveform as string", epics.caget("T:WAVE:CHAR", as_string=True, timeout=T), "abc")
check("string waveform", list(epics.caget("T:WAVE:STRING", timeout=T)), ["x", "yy", "zzz"])
check("enum waveform", list(epics.caget("T:WAVE:ENUM", timeout=T)), [0, 1, 2])

# A 4 MiB frame (2048 x 1024 uint16 served as DBR_SHORT).
img = epics.caget("T:IMAGE", timeout=20)
want = (np.arange(2048 * 1024, dtype=np.uint64) * 7 + 3).astype(np.uint16).view(np.int16)
check("image size", len(img), 2048 * 1024)
check("image contents", bool(np.array_equal(np.asarray(img, dtype=np.int16), want)), True)
print("PASS")
