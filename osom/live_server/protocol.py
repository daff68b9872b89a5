"""The live view's WebSocket protocol: what the page may send, checked, and what it receives.

Client -> server (one JSON object per text message, at most :data:`MAX_MESSAGE_BYTES`
bytes, at most :data:`RATE` messages a second sustained with bursts of :data:`BURST`):

``{"cmd": "lever", "name": "slew"|"boom"|"jib"|"winch", "value": x}``
    an operator lever, in the unit :meth:`osom.live.Live.set_lever` takes (slew, boom,
    jib: the rate of the controller's reference, rad/s or m/s of stroke; winch: its speed,
    m/s, + pays out); ``|x|`` at most the lever's full scale (the hello message's
    ``levers``: the controllers' speed limit ``v_max``, the winch 0.5 m/s);
``{"cmd": "estop", "on": true|false}``           -> ``Live.estop(on)`` (``on`` may be left out: true)
``{"cmd": "sea", "hs": .., "tp": .., "heading": .., "ramp": ..}``  (any of them) -> ``Live.set_sea``
    (m, s, rad the waves travel towards from north, s of simulated time)
``{"cmd": "dp", "north": .., "east": .., "heading": ..}``          (any of them) -> ``Live.set_dp``
    (m, m, rad)
``{"cmd": "pause"}``, ``{"cmd": "resume"}``, ``{"cmd": "step"}``

A message that breaks these rules is refused with ``{"type": "error", "error": "..."}`` to
that client alone (the run goes on), as is a command the run refuses (a Live method that
returns False: a lever while the e-stop is on); a command that was carried out is
acknowledged with ``{"type": "ack", "cmd": ...}``.

Server -> client, one JSON object per text message:

``{"type": "hello", ...}``, once on connect
    ``case`` (its name); ``bodies``: per body ``name``, ``colour`` (RGB 0-1), ``nodes`` (x, y,
    z per node in the body's own frame, NED, m, flat) and ``faces`` (three 0-based node
    indices each, flat); ``carpet``: the wave carpet's ``nodes`` (north, east, down, m: the
    still water, flat, north the fastest index) and ``faces``, ``size`` (nodes north, east);
    ``wire``: the number of the wire's nodes drawn (0: none); ``panels``: per panel ``name``,
    ``items`` (``signal``: the frame's ``sig`` key, ``label``, ``unit`` shown, ``factor``: the
    SI value times it is the value shown) and ``criteria`` (indices into ``criteria``);
    ``criteria``: per criterion ``name``, ``describe``, ``limit``, ``unit``, ``sense`` ("max" /
    "min"), ``stat``, ``source``; ``fps`` (frames a second sent); ``levers``: per lever its
    ``full`` scale and ``unit``; ``limits``: ``max_message_bytes``, ``rate``, ``burst`` (above).
``{"type": "state", "estop": bool, "paused": bool, "seq": n}``
    the run's e-stop and pause: after the hello, and to every client after an ``estop``,
    ``pause`` or ``resume`` was carried out (a page shows these, not its own guess); ``seq``
    the last frame encoded when it was read: a frame of that number or lower still on its
    way carries an older state.
``{"type": "frame", ...}``, per frame
    ``seq`` (this server's frame number), ``t`` (simulated time, s), ``lag`` (simulated minus
    wall time when published, s), ``poses``: per body of the hello's ``bodies``, in order, 12
    numbers: its rotation matrix R (body to NED, row-major) then its origin r (NED, m);
    ``wire`` (x, y, z of each wire node, NED, m, flat); ``eta``: the wave elevation (m, up) at
    each carpet node, in the carpet's node order; ``sig``: {signal: value} in SI units;
    ``crit``: each criterion's value at this frame, in the order of the hello's
    ``criteria``; ``estop``, ``paused`` as the state message; ``sea``: the sea state as
    last asked (``hs`` m, ``tp`` s, ``heading`` rad: :meth:`osom.live.Live.sea_state`; not in
    a calm-water run's or a replay's frames).
``{"type": "ack", "cmd": ...}``, ``{"type": "error", "error": "...", "cmd": ...}``
    above.
``{"type": "ended", "t": s}``
    the run has ended (t_end, a failure or a replay's end) and the server is closing: the
    page stops reconnecting.

Besides ``/ws``, the server answers ``GET /state`` with its run's statistics as JSON
(:meth:`osom.live.Live.stats` and the server's own counts) and ``GET /`` with the page.
"""
from __future__ import annotations

import json
import math
import time

from ..live import LEVERS, SEA_RANGES, _as_float, check_sea

__all__ = ["ProtocolError", "parse", "RateLimit", "dumps", "clean", "MAX_MESSAGE_BYTES", "RATE", "BURST", "COMMANDS",
           "LEVER_UNITS"]

#: the largest message accepted (bytes of UTF-8); the longest valid one is about 120
MAX_MESSAGE_BYTES = 1024
#: messages a second a client may send, sustained, and the burst it may send at once
#: (a gamepad polled at 60 Hz moving four levers sends up to 240 a second while they move)
RATE, BURST = 300.0, 600
#: command -> {field: (kind, low, high, unit)}; kind "num" (a finite number in [low, high]),
#: "bool", "lever" (a lever name), "sea" (osom.live.check_sea's range and message: Live.set_sea's own)
COMMANDS = {
    "lever": {"name": ("lever", None, None, ""), "value": ("num", -math.inf, math.inf, "")},
    "estop": {"on": ("bool", None, None, "")},
    "sea": {k: ("sea", lo, hi, unit) for k, (lo, hi, unit) in SEA_RANGES.items()},
    "dp": {"north": ("num", -1e4, 1e4, "m"), "east": ("num", -1e4, 1e4, "m"),
           "heading": ("num", -2 * math.pi, 2 * math.pi, "rad")},     # dp.psi_set's range (Live.set_dp's)
    "pause": {}, "resume": {}, "step": {},
}
_REQUIRED = {"lever": ("name", "value"), "estop": (), "sea": (), "dp": ()}


class ProtocolError(ValueError):
    """A message the server refuses (the text goes back to the client that sent it)."""


def parse(text, levers: dict | None = None) -> dict:
    """The checked command of one client message (``text``: str or bytes), or
    :class:`ProtocolError` saying what is wrong.  ``levers``: lever -> full scale (the
    largest ``|value|`` allowed)."""
    if isinstance(text, (bytes, bytearray)):
        raise ProtocolError("binary messages are not accepted: send a JSON object as text")
    n = len(text.encode("utf-8", "surrogatepass"))
    if n > MAX_MESSAGE_BYTES:
        raise ProtocolError(f"message of {n} bytes refused: allowed at most {MAX_MESSAGE_BYTES} bytes")
    try:
        msg = json.loads(text, parse_constant=float)        # NaN, Infinity: refused below, named as sent
    except ValueError as e:
        raise ProtocolError(f"not JSON: {e}") from None
    if not isinstance(msg, dict):
        raise ProtocolError(f"expected a JSON object with a 'cmd', got {type(msg).__name__}")
    cmd = msg.get("cmd")
    if not isinstance(cmd, str) or cmd not in COMMANDS:     # a list or object: unhashable, not a name
        raise ProtocolError(f"cmd = {cmd!r} is unknown: allowed {', '.join(map(repr, COMMANDS))}")
    fields = COMMANDS[cmd]
    extra = sorted(set(msg) - set(fields) - {"cmd"})
    if extra:
        raise ProtocolError(f"{cmd}: unknown field(s) {', '.join(map(repr, extra))}: allowed "
                            f"{', '.join(map(repr, fields)) or 'none'}")
    out = {"cmd": cmd}
    for name, (kind, lo, hi, unit) in fields.items():
        if name not in msg:
            continue
        v = msg[name]
        if kind == "bool":
            if not isinstance(v, bool):
                raise ProtocolError(f"{cmd}.{name} = {v!r}: allowed true or false")
        elif kind == "lever":
            if not isinstance(v, str) or v not in LEVERS:
                raise ProtocolError(f"lever name = {v!r} is unknown: allowed {', '.join(map(repr, LEVERS))}")
        elif kind == "sea":
            try:
                v = check_sea(name, v)
            except ValueError as e:
                raise ProtocolError(str(e)) from None
        else:
            v = _as_float(v)
            if not isinstance(v, float) or not math.isfinite(v) or not lo <= v <= hi:
                span = (f"a number in [{lo:g}, {hi:g}] {unit}".rstrip() if math.isfinite(lo) and math.isfinite(hi)
                        else "a finite number" + (" (within the lever's full scale: the hello's levers)"
                                                  if cmd == "lever" else ""))
                raise ProtocolError(f"{cmd}.{name} = {v!r} is out of range: allowed {span}")
        out[name] = v
    missing = [f for f in _REQUIRED.get(cmd, ()) if f not in out]
    if missing:
        raise ProtocolError(f"{cmd}: missing field(s) {', '.join(map(repr, missing))}")
    if cmd in ("sea", "dp") and len(out) == 1:
        raise ProtocolError(f"{cmd}: give at least one of {', '.join(map(repr, fields))}")
    if cmd == "estop":
        out.setdefault("on", True)
    if cmd == "lever" and levers is not None:
        if out["name"] not in levers:
            raise ProtocolError(f"lever name = {out['name']!r}: this case has no such lever (its levers: "
                                f"{', '.join(map(repr, levers)) or 'none'})")
        full = levers[out["name"]]
        if abs(out["value"]) > full:
            raise ProtocolError(f"lever {out['name']} value = {out['value']!r} is out of range: allowed "
                                f"[{-full:g}, {full:g}] ({LEVER_UNITS[out['name']]})")
    return out


#: the unit of each lever's value
LEVER_UNITS = {"slew": "rad/s of the slew reference", "boom": "m/s of the boom cylinder's reference stroke",
               "jib": "m/s of the jib cylinder's reference stroke", "winch": "m/s of winch speed, + pays out"}


class RateLimit:
    """A token bucket: ``rate`` messages a second, ``burst`` at once; :meth:`take` says
    whether one more message may pass now."""

    def __init__(self, rate: float = RATE, burst: int = BURST, clock=time.monotonic):
        self.rate, self.burst, self._clock = float(rate), float(burst), clock
        self._tokens, self._t = float(burst), clock()

    def take(self) -> bool:
        """True (and one token spent) when a message may pass now; False when over the rate."""
        now = self._clock()
        self._tokens = min(self.burst, self._tokens + (now - self._t) * self.rate)
        self._t = now
        if self._tokens >= 1.0:
            self._tokens -= 1.0
            return True
        return False


def dumps(obj) -> str:
    """Compact JSON (no spaces; NaN as null, which JSON has no other spelling for)."""
    return json.dumps(obj, separators=(",", ":"), allow_nan=False, default=_default)


def _default(o):
    raise TypeError(f"not JSON: {type(o).__name__}")


def clean(x: float, digits: int):
    """A float rounded to ``digits`` decimals for the wire, None where not finite."""
    return round(x, digits) if math.isfinite(x) else None
