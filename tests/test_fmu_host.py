"""osom's FMU as a host sees it: calls in the wrong order or with bad arguments get an error
status and a logged message, never a crash of the host's process.

Each probe drives the FMU's library through ctypes (FMPy refuses some of these calls, such
as NULL arrays) in a subprocess of its own, so a segfault or an abort there is a return code
(-11, -6), not this test run dying; the subprocess imports neither osom nor NumPy (fast).
Every test here was seen failing before the fix it goes with (a crash, an abort, or a call
taken that should have been refused); what the FMI standard leaves open is said where it is
tested.  The orders of calls, arguments and FMU-state misuses that already behaved (doStep
before initialisation or after terminate, exitInitializationMode without enter, terminate
twice, reset and run again: the same rows, two instances alive and freed in either order,
a wrong GUID, a missing resources folder, value references out of range, NaN / inf / huge
parameters and inputs, step sizes 0, negative, NaN, inf, a communication point that is not
the FMU's time, a step of 1e9 s, short or damaged serialised states) are not repeated here.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

import osom
from osom import fmu

pytest.importorskip("fmpy")
from fmpy import extract  # noqa: E402

#: the probe's harness: the library of the FMU unzipped in D (FMI version V), one instance
#: API over both versions, and the messages the logger got in MSGS
HARNESS = r'''
import ctypes as C, json, re, sys
D, V = sys.argv[1], sys.argv[2]
V3 = V == "3.0"
md = open(D + "/modelDescription.xml").read()
TOKEN = re.search(r'(?:guid|instantiationToken)="([^"]*)"', md).group(1).encode()
VR = {m.group(1): int(m.group(2)) for m in re.finditer(r'name="([^"]*)" valueReference="(\d+)"', md)}
MSGS = []
L = C.CDLL(D + ("/binaries/x86_64-linux/" if V3 else "/binaries/linux64/") + "single_cylinder.so")
P = C.c_void_p
LOG2 = C.CFUNCTYPE(None, P, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p)
LOG3 = C.CFUNCTYPE(None, P, C.c_int, C.c_char_p, C.c_char_p)
log2 = LOG2(lambda env, inst, st, cat, m: MSGS.append(m.decode()))
log3 = LOG3(lambda env, st, cat, m: MSGS.append(m.decode()))
class CB(C.Structure):
    _fields_ = [("logger", LOG2), ("alloc", P), ("free", P), ("step", P), ("env", P)]
cb = CB(log2, None, None, None, None)
def fn(name2, name3, args, res=C.c_int):
    f = getattr(L, name3 if V3 else name2)
    f.argtypes, f.restype = args, res
    return f
if V3:
    _inst = fn("", "fmi3InstantiateCoSimulation", [C.c_char_p, C.c_char_p, C.c_char_p, C.c_int, C.c_int, C.c_int,
                                                    C.c_int, P, C.c_size_t, P, LOG3, P], P)
    def inst(tol=None):
        return _inst(b"a", TOKEN, (D + "/resources").encode(), 0, 0, 0, 0, None, 0, None, log3, None)
    _enter = fn("", "fmi3EnterInitializationMode", [P, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double])
    def enter(c, tol=None):
        return _enter(c, tol is not None, tol or 0.0, 0.0, 0, 0.0)
    _step = fn("", "fmi3DoStep", [P, C.c_double, C.c_double, C.c_int, P, P, P, P])
    def step(c, t, h):
        return _step(c, t, h, 1, None, None, None, None)
    _get = fn("", "fmi3GetFloat64", [P, P, C.c_size_t, P, C.c_size_t])
    _set = fn("", "fmi3SetFloat64", [P, P, C.c_size_t, P, C.c_size_t])
    _gets = fn("", "fmi3GetString", [P, P, C.c_size_t, P, C.c_size_t])
    _sets = fn("", "fmi3SetString", [P, P, C.c_size_t, P, C.c_size_t])
    get, set, gets, sets = [lambda c, vr, n, v, f=f: f(c, vr, n, v, n) for f in (_get, _set, _gets, _sets)]
else:
    _inst = fn("fmi2Instantiate", "", [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.POINTER(CB), C.c_int, C.c_int],
               P)
    def inst():
        return _inst(b"a", 1, TOKEN, ("file://" + D + "/resources").encode(), C.byref(cb), 0, 0)
    _setup = fn("fmi2SetupExperiment", "", [P, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double])
    _enter = fn("fmi2EnterInitializationMode", "", [P])
    def enter(c, tol=None):
        return _setup(c, tol is not None, tol or 0.0, 0.0, 0, 0.0) or _enter(c)
    _step = fn("fmi2DoStep", "", [P, C.c_double, C.c_double, C.c_int])
    def step(c, t, h):
        return _step(c, t, h, 1)
    get, set, gets, sets = [fn(n, "", [P, P, C.c_size_t, P]) for n in ("fmi2GetReal", "fmi2SetReal",
                                                                       "fmi2GetString", "fmi2SetString")]
exit_init = fn("fmi2ExitInitializationMode", "fmi3ExitInitializationMode", [P])
terminate = fn("fmi2Terminate", "fmi3Terminate", [P])
free_instance = fn("fmi2FreeInstance", "fmi3FreeInstance", [P], None)
get_state = fn("fmi2GetFMUstate", "fmi3GetFMUState", [P, P])
set_state = fn("fmi2SetFMUstate", "fmi3SetFMUState", [P, P])
free_state = fn("fmi2FreeFMUstate", "fmi3FreeFMUState", [P, P])
state_size = fn("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize", [P, P, P])
serialize = fn("fmi2SerializeFMUstate", "fmi3SerializeFMUState", [P, P, P, C.c_size_t])
deserialize = fn("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState", [P, P, C.c_size_t, P])
def start():
    c = inst()
    assert c and not enter(c) and not exit_init(c), MSGS
    return c
def vrs(*names):
    return (C.c_uint * len(names))(*[VR[n] for n in names])
def reals(*v):
    return (C.c_double * len(v))(*v)
def value(c, name):
    v = reals(0.0)
    assert get(c, vrs(name), 1, v) == 0, MSGS
    return v[0]
def new_state(c):
    s = P()
    assert get_state(c, C.byref(s)) == 0 and s.value, MSGS
    return s
def blob(c, s):
    n = C.c_size_t()
    assert state_size(c, s, C.byref(n)) == 0, MSGS
    b = C.create_string_buffer(n.value)
    assert serialize(c, s, b, n.value) == 0, MSGS
    return b.raw
def out(*v):
    print(json.dumps(list(v) + [MSGS]))
'''


@pytest.fixture(scope="module", params=["2.0", "3.0"])
def unzipped(request, tmp_path_factory):
    d = tmp_path_factory.mktemp("host")
    path = fmu.export(osom.cases.single_cylinder(t_end=2.0), d / "sc.fmu", fmi_version=request.param)
    return extract(str(path), unzipdir=str(d / "x")), request.param


def probe(unzipped, code):
    """Run code after the harness in a subprocess: its out(...) values and the messages
    logged, or AssertionError with the return code (-11: a segfault, -6: an abort)."""
    d, version = unzipped
    r = subprocess.run([sys.executable, "-P", "-c", HARNESS + code, d, version], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


ERROR = 3       # fmi2Error and fmi3Error


def test_null_arrays_with_values_asked_are_an_error_not_a_segfault(unzipped):
    """Get/SetReal (Float64) and Get/SetString with a NULL array of value references or of
    values and n = 1: an error status and a message saying which array is NULL; n = 0 with
    NULL arrays is a call that does nothing (OK).  Seen failing: each segfaulted (-11)."""
    got = probe(unzipped, r'''
c = start()
x, vtf = vrs("cylinder.x"), vrs("vtf")
rcs = [get(c, None, 1, reals(0.0)), get(c, x, 1, None), set(c, None, 1, reals(0.0)), set(c, vrs("cylinder.f_ext"), 1, None),
       gets(c, None, 1, (C.c_char_p * 1)()), gets(c, vtf, 1, None), sets(c, vtf, 1, None),
       get(c, None, 0, None), set(c, None, 0, None), gets(c, None, 0, None), sets(c, None, 0, None)]
out(rcs, step(c, 0.0, 0.1))
''')
    rcs, step_rc, msgs = got
    assert rcs == [ERROR] * 7 + [0] * 4
    assert msgs[0] == "the array of value references is NULL for 1 variables"
    assert msgs[1] == "the array of values is NULL for 1 variables"
    assert len(msgs) == 7
    assert step_rc == 0                        # the instance goes on


def test_fmu_state_pointers_freed_twice_or_never_made_are_refused(unzipped):
    """An FMU state pointer is looked up among the live ones before it is read: one freed
    already (set, freed again, sized, serialised, updated by GetFMUstate), a pointer to
    memory that is no state, and a non-NULL uninitialised *FMUstate given to GetFMUstate
    are an error status naming the misuse.  Seen failing: freeing twice aborted (-6,
    'double free'), GetFMUstate wrote a state over the host's 32 bytes (a segfault later),
    and the others read freed or foreign memory (refused only by luck, or taken).  A live
    state of another instance of the same FMU is restored there (the standard leaves it
    open; osom takes it, see test_fmu's tunable-parameter test); the states of an
    instance go with it (FMI 3.0's FreeInstance frees what the instance allocated)."""
    got = probe(unzipped, r'''
c = start()
s = new_state(c)
dead = P(s.value)
rc_free = free_state(c, C.byref(s))
junk = C.create_string_buffer(b"\xff" * 64)
foreign = P(C.addressof(junk))
n = C.c_size_t()
rcs = [set_state(c, dead), free_state(c, C.byref(P(dead.value))), state_size(c, dead, C.byref(n)),
       serialize(c, dead, C.create_string_buffer(4096), 4096), get_state(c, C.byref(P(dead.value))),
       set_state(c, foreign), get_state(c, C.byref(foreign)), free_state(c, C.byref(foreign))]
assert junk.raw[:64] == b"\xff" * 64               # not written over
# a live state of another instance: restored; freed with its instance: refused after
b = start()
assert step(b, 0.0, 0.5) == 0
sb = new_state(b)
took = set_state(c, sb), value(c, "cylinder.x") == value(b, "cylinder.x"), step(c, 0.5, 0.1)
free_instance(b)
out(rc_free, rcs, took, set_state(c, sb), free_state(c, C.byref(sb)), step(c, 0.6, 0.1))
''')
    rc_free, rcs, took, gone_set, gone_free, step_rc, msgs = got
    assert rc_free == 0 and rcs == [ERROR] * 8
    assert took == [0, True, 0] and (gone_set, gone_free, step_rc) == (ERROR, ERROR, 0)
    assert sum("is not one this FMU made and has not freed" in m for m in msgs) == 10
    assert "pass a NULL one for a new state" in msgs[4]


def test_serialising_to_a_null_buffer_and_deserialising_over_the_host_s_pointer(unzipped):
    """SerializeFMUstate into a NULL buffer: an error, not a segfault.  DeSerializeFMUstate
    writes *FMUstate: over a live state of this model it updates that one in place (the
    pointer the host holds stays valid, as GetFMUstate does); any other pointer there is an
    output only: a new state, the old pointer never freed nor read (the standard says only
    that the function returns a state; osom freed whatever *FMUstate held, an abort or
    heap damage for an uninitialised pointer).  Seen failing: the NULL buffer segfaulted
    and the stale pointer given to DeSerialize was freed (an abort, -6)."""
    got = probe(unzipped, r'''
c = start()
assert step(c, 0.0, 0.5) == 0
s = new_state(c)
raw = blob(c, s)
rc_null = serialize(c, s, None, len(raw))
keep = P(s.value)
rc_same = deserialize(c, raw, len(raw), C.byref(keep))
junk = C.create_string_buffer(b"\x11" * 64)
stale = P(C.addressof(junk))
rc_new = deserialize(c, raw, len(raw), C.byref(stale))
out(rc_null, rc_same, keep.value == s.value, rc_new, stale.value not in (None, C.addressof(junk)),
    junk.raw[:64] == b"\x11" * 64, set_state(c, stale), step(c, 0.5, 0.1), free_state(c, C.byref(stale)),
    free_state(c, C.byref(s)))
''')
    assert got[:-1] == [ERROR, 0, True, 0, True, True, 0, 0, 0, 0]
    assert got[-1] == ["the buffer for the state is NULL"]


@pytest.mark.parametrize("where, value, message", [
    ("t", "float('nan')", "the FMU state's time = nan s is not finite"),
    ("t", "float('inf')", "the FMU state's time = inf s is not finite"),
    ("y0", "float('nan')", "the FMU state's entry 0 (pump_out.p) = nan is not finite"),
    ("u3", "2.0", "the FMU state's input valve.hold = 2 is out of range: allowed [0, 1] -"),
])
def test_a_damaged_serialised_state_is_refused_when_restored(unzipped, where, value, message):
    """A serialised state whose bytes were damaged but whose size and header are right
    deserialises (the bytes are only numbers), but SetFMUstate refuses a time or a state
    that is not finite and an input out of its range (Simulator.set_state's and
    set_input's checks), naming the entry, and the instance stays where it was and steps
    on.  Seen failing: a NaN time was taken (every step after refused: 'the communication
    point is not the FMU's time nan s'), a NaN state was taken (the next step a solver
    failure), valve.hold = 2 taken."""
    got = probe(unzipped, r'''
import struct
c = start()
assert step(c, 0.0, 0.5) == 0
s = new_state(c)
raw = bytearray(blob(c, s))
head = len(b"osom-fmu-state-2") + 1 + 12
nstate = struct.unpack_from("i", raw, head - 12)[0]
where = "WHERE"
off = head + 8 * {"t": 0, "y": 1, "u": 1 + nstate}[where[0]] + 8 * int(where[1:] or 0)
struct.pack_into("d", raw, off, VALUE)
d = P()
rc_d = deserialize(c, bytes(raw), len(raw), C.byref(d))
out(rc_d, set_state(c, d), step(c, 0.5, 0.1))
'''.replace("WHERE", where).replace("VALUE", value))
    assert got[:3] == [0, ERROR, 0]
    assert got[3] == [message]


def test_a_tolerance_no_step_can_meet_is_refused_naming_it(unzipped):
    """The experiment's tolerance below 1e-14 (solver.rtol's range: below about 100 machine
    epsilons no step can meet it): refused when the host sets it (fmi2SetupExperiment,
    fmi3EnterInitializationMode) naming the tolerance and [1e-14, 1).  Seen failing: 1e-300
    was taken and the first step failed with CVODE's CV_TOO_MUCH_ACC.  1e-10 is taken."""
    got = probe(unzipped, r'''
c = inst()
rc_bad = enter(c, 1e-300)
rc_ok = enter(c, 1e-10)
out(rc_bad, rc_ok, exit_init(c), step(c, 0.0, 0.1))
''')
    assert got[:4] == [ERROR, 0, 0, 0]
    assert got[4] == ["the tolerance = 1e-300 is out of range: allowed [1e-14, 1) (solver.rtol's range; below about "
                      "100 machine epsilons no step can meet it)"]


def test_no_input_is_set_after_terminate_and_a_nan_one_before_initialisation_is_named(unzipped):
    """FMI 2.0's and 3.0's state machines allow no Set call in Terminated: an input set
    there is an error status (after a reset it is taken again).  An input set to NaN
    before the model is built names its value reference (after, Simulator.set_input's
    message names the input).  Seen failing: the input after terminate was taken (OK)
    and the NaN one said only 'an input must be finite'."""
    got = probe(unzipped, r'''
reset = fn("fmi2Reset", "fmi3Reset", [P])
f = vrs("cylinder.f_ext")
c = inst()
rc_nan = set(c, f, 1, reals(float("nan")))
assert not enter(c) and not exit_init(c) and step(c, 0.0, 0.1) == 0
rc_nan_after = set(c, f, 1, reals(float("nan")))
terminate(c)
rc_term = set(c, f, 1, reals(1.0))
out(rc_nan, rc_nan_after, rc_term, reset(c), set(c, f, 1, reals(1.0)))
''')
    assert got[:5] == [ERROR, ERROR, ERROR, 0, 0]
    assert re.fullmatch(r"input \(value reference \d+\) = nan is not finite", got[5][0]), got[5]
    assert got[5][1:] == ["input cylinder.f_ext = nan is not finite", "no input is set after terminate (reset first)"]


def test_a_model_that_cannot_be_built_when_read_in_initialisation_can_be_mended(unzipped):
    """In initialisation mode (where FMI 2.0 and 3.0 allow GetReal), a parameter set out of
    range makes the model unbuildable: a GetReal of a state then is an error naming the
    parameter, and the host may set it again and initialise.  Seen failing: the failed read
    put the instance in its error state: the corrected value was refused as 'parameter
    cylinder.d_piston is fixed: set it before initialisation ends' (initialisation had not
    ended) and ExitInitializationMode as 'not in initialisation mode'."""
    got = probe(unzipped, r'''
c = inst()
assert not enter(c)
d = vrs("cylinder.d_piston")
rc_set = set(c, d, 1, reals(-1.0))
v = reals(0.0)
rc_get = get(c, vrs("cylinder.x"), 1, v)
out(rc_set, rc_get, set(c, d, 1, reals(0.4)), exit_init(c), step(c, 0.0, 0.1))
''')
    assert got[:5] == [0, ERROR, 0, 0, 0]
    assert got[5] == ["cylinder.d_piston = -1 is out of range: allowed (0, 10] m"]


def test_a_step_lost_in_the_rounding_of_the_time_says_so(unzipped):
    """A step h > 0 that t + h rounds away (h = 1 s at t = 1e300 s, the experiment's start):
    an error saying so.  Seen failing: 'the communication step size = 1 s is out of range:
    allowed (0, inf) s' (1 s is inside that range)."""
    got = probe(unzipped, r'''
c = inst()
if V3:
    rc = _enter(c, 0, 0.0, 1e300, 0, 0.0)
else:
    rc = _setup(c, 0, 0.0, 1e300, 0, 0.0) or _enter(c)
assert rc == 0 and exit_init(c) == 0, MSGS
out(step(c, 1e300, 1.0))
''')
    assert got[0] == ERROR
    assert got[1] == ["the communication step size = 1 s is lost in the rounding of the time 1e+300 s "
                      "(t + h == t): allowed a step that advances the time"]


def test_instantiate_without_a_resource_location_says_so(unzipped):
    """Instantiate with a NULL or empty resource location (FMI 2.0's fmuResourceLocation
    URI, FMI 3.0's resourcePath), or in FMI 2.0 a URI that is not a file: NULL, the reason
    logged.  Seen failing: NULL and '' were read as '/case.osom' (a file of that name in
    the root folder would have been taken for the case), an http URI as a relative path
    ('cannot read the case description http://...')."""
    got = probe(unzipped, r'''
rcs = []
for res in (None, b"") + (() if V3 else (b"http://example.com/resources",)):
    if V3:
        c = _inst(b"a", TOKEN, res, 0, 0, 0, 0, None, 0, None, log3, None)
    else:
        c = _inst(b"a", 1, TOKEN, res, C.byref(cb), 0, 0)
    rcs.append(c is None)
out(rcs)
''')
    assert got[0] == [True] * (2 if unzipped[1] == "3.0" else 3)
    msgs = got[1]
    what = "resourcePath" if unzipped[1] == "3.0" else "fmuResourceLocation"
    assert msgs[:2] == [f"no resource location given ({what} is NULL or empty): the FMU reads its case from its "
                        f"resources folder"] * 2
    if unzipped[1] == "2.0":
        assert msgs[2] == ("fmuResourceLocation = http://example.com/resources is not a file URI: the FMU reads its "
                           "case from its resources folder (file:///...)")
