"""pyepics writes (with and without waiting for completion), monitors, and meets denied writes.

T:SLOW completes its put-callback 300 ms after the write, as a motor record does at the end of a
move. T:RO is read-only; T:HOSTONLY is writable only from a host that is not this one;
T:WRITABLE_HERE is writable from this host's name.
"""
import socket
import sys
import time

import epics


def fail(msg):
    sys.exit("FAIL " + msg)


T = 5.0

# caput without and with wait, read back.
if epics.caput("T:DOUBLE", 1.25, wait=True, timeout=T) != 1:
    fail("caput T:DOUBLE wait")
if abs(epics.caget("T:DOUBLE", timeout=T) - 1.25) > 1e-9:
    fail("T:DOUBLE after caput")
epics.caput("T:LONG", 17, wait=False)
time.sleep(0.3)
if epics.caget("T:LONG", timeout=T) != 17:
    fail("T:LONG after caput without wait")
epics.caput("T:ENUM", "Auto", wait=True, timeout=T)
if epics.caget("T:ENUM", timeout=T) != 2:
    fail("T:ENUM after caput of a state string")
epics.caput("T:STRING", "written", wait=True, timeout=T)
if epics.caget("T:STRING", timeout=T) != "written":
    fail("T:STRING after caput: %r" % epics.caget("T:STRING", timeout=T))
epics.caput("T:WAVE:DOUBLE", [9.0, 8.0, 7.0], wait=True, timeout=T)
got = list(epics.caget("T:WAVE:DOUBLE", timeout=T))
if got != [9.0, 8.0, 7.0]:
    fail(f"T:WAVE:DOUBLE after caput of 3 elements: {got}")
print("ok   caput of scalars, enum state, string and array")

# A put-callback that completes late: wait=True returns only after completion.
t0 = time.monotonic()
if epics.caput("T:SLOW", 4.0, wait=True, timeout=T) != 1:
    fail("caput T:SLOW wait")
dt = time.monotonic() - t0
if dt < 0.25:
    fail(f"caput T:SLOW returned after {dt:.3f} s, before the server completed it")
if abs(epics.caget("T:SLOW", timeout=T) - 4.0) > 1e-9:
    fail("T:SLOW after completion")
print(f"ok   put-callback completed late ({dt:.3f} s)")

# camonitor: first update at once, then every posted change.
seen = []
pv = epics.PV("T:DOUBLE", auto_monitor=True, callback=lambda value=None, **kw: seen.append(value))
pv.wait_for_connection(T)
deadline = time.monotonic() + T
while not seen and time.monotonic() < deadline:
    time.sleep(0.01)
if not seen:
    fail("no first monitor update")
for v in (2.0, 3.0, 4.0):
    epics.caput("T:DOUBLE", v, wait=True, timeout=T)
deadline = time.monotonic() + T
while (not seen or seen[-1] != 4.0) and time.monotonic() < deadline:
    time.sleep(0.01)
if seen[-1] != 4.0 or 3.0 not in seen:
    fail(f"monitor updates: {seen}")
pv.clear_callbacks()
pv.disconnect()
print(f"ok   monitor updates {seen}")

# Denied writes: access rights tell the client before it tries.
ro = epics.PV("T:RO")
ro.wait_for_connection(T)
if not ro.read_access or ro.write_access:
    fail(f"T:RO access read={ro.read_access} write={ro.write_access}")
try:
    ro.put(5.0, wait=True, timeout=T)
    fail("put to read-only T:RO succeeded")
except Exception as e:  # pyepics raises on ECA_NOWTACCESS
    print(f"ok   read-only put refused: {e}")
if epics.caget("T:RO", timeout=T) != 1.0:
    fail("T:RO changed")

host = epics.PV("T:HOSTONLY")
host.wait_for_connection(T)
if host.write_access:
    fail(f"T:HOSTONLY writable from {socket.gethostname()}")
try:
    host.put(5.0, wait=True, timeout=T)
    fail("put to T:HOSTONLY succeeded from a host not on its list")
except Exception as e:
    print(f"ok   put from a host not on the list refused: {e}")

here = epics.PV("T:WRITABLE_HERE")
here.wait_for_connection(T)
if not here.write_access:
    fail("T:WRITABLE_HERE not writable from this host")
if here.put(6.0, wait=True, timeout=T) != 1 or abs(epics.caget("T:WRITABLE_HERE", timeout=T) - 6.0) > 1e-9:
    fail("put to T:WRITABLE_HERE")
print("ok   put from a listed host accepted")
print("PASS")
