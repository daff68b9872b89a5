"""``osom live``: a paced run served to browsers (starlette + uvicorn, HTTP and WebSocket).

    >>> srv = osom.live_server.start(osom.cases.crane_operation(), port=0)   # a thread of its own
    >>> srv.url                        # 'http://127.0.0.1:PORT/': open it in a browser
    >>> res = srv.stop()               # the Live run's Results

The server binds to 127.0.0.1 unless told another ``host``: anyone who can reach the
host and port can watch the simulation and move its levers (there is no login).

One pump thread waits on the Live run's frames (``Live.frames``, which wakes at each frame
published), encodes each once (:meth:`Scene.frame`) and hands it to the event loop, which
passes it to every connected browser at once (no polling interval between a frame and its
sending).
Each browser has its own small queue (``client_queue`` frames): a slow browser drops its
oldest frames and never holds up the others or the solver, which runs in its own thread.
A browser that connects (or reconnects) gets the scene, then the latest frame at once.
A WebSocket from a page of another origin is refused, and on a loopback address only the
machine's own names are accepted in the Host header (no DNS rebinding).
Its messages are checked (:mod:`osom.live_server.protocol`: JSON schema, size, rate);
a bad one is answered with an error to that browser alone.  Levers a browser holds are
released (set to 0) when it disconnects.
"""
from __future__ import annotations

import asyncio
import contextlib
import math
import threading
import time
from collections import deque
from pathlib import Path
from urllib.parse import urlsplit

from . import protocol
from .protocol import ProtocolError, RateLimit, dumps, parse
from .scene import Scene

__all__ = ["LiveServer", "start", "serve", "open_session", "open_replay", "serve_replay", "lever_scales", "STATIC", "WS_MAX_SIZE", "WINCH_FULL"]

STATIC = Path(__file__).with_name("static")
#: frames larger than this close the connection (the WebSocket layer's own limit); messages
#: between protocol.MAX_MESSAGE_BYTES and this are answered with an error
WS_MAX_SIZE = 64 * 1024
#: the winch lever's full scale (m/s): half the case's winch_speed range (+-1 m/s)
WINCH_FULL = 0.5


def lever_scales(case, inputs=None) -> dict:
    """lever -> full scale: the slew, boom and jib controllers' speed limit ``v_max`` (the
    lever at full deflection asks the reference for the speed the controller allows) and
    :data:`WINCH_FULL` for the winch.  ``inputs`` (the model's input names): only the levers
    whose input the case has (:data:`osom.live.LEVERS`; a vessel without a crane has none,
    and the page shows none)."""
    from ..live import LEVERS
    p = case.params()
    out = {}
    for lever in ("slew", "boom", "jib"):
        out[lever] = float(p.get(f"{lever}_ctrl.v_max", 0.1))
    out["winch"] = WINCH_FULL
    if inputs is not None:
        have = set(inputs)
        out = {k: v for k, v in out.items() if LEVERS[k][0] in have}
    return out


#: the commands that only move the clock (all a replay takes)
_CLOCK = ("pause", "resume", "step")
#: the commands after which every page is sent the run's state (e-stop, pause)
_STATE_CMDS = ("estop", "pause", "resume")


def _tell(loop, fn, *args) -> bool:
    """``fn(*args)`` in the event loop ``loop`` from another thread; False when the loop has
    closed (a shutdown that stopped waiting for the pump: nothing is left to tell)."""
    try:
        loop.call_soon_threadsafe(fn, *args)
    except RuntimeError:        # "Event loop is closed"
        return False
    return True


class _Client:
    def __init__(self, ws, frames: int, rate: float, burst: int):
        self.ws = ws
        self.frames = deque(maxlen=frames)
        self.replies = deque(maxlen=64)
        self.event = asyncio.Event()
        self.sending = False            # a message handed to the socket, not yet sent
        self.dropped = 0
        self.limit = RateLimit(rate, burst)

    def push(self, msg: str) -> None:
        if len(self.frames) == self.frames.maxlen:
            self.dropped += 1
        self.frames.append(msg)
        self.event.set()

    def reply(self, obj) -> None:
        self.replies.append(dumps(obj))
        self.event.set()


class LiveServer:
    """Serve ``live`` (an :class:`osom.live.Live`, or anything with its public methods)
    whose frames carry ``scene.signals``.  ``refuse``: why the run cannot be steered (a
    replay); then only pause, resume and step are carried out, every other command is
    answered with an error saying so.  :meth:`start` runs it in a thread (Jupyter,
    tests, the command line, which then :meth:`wait` s); :meth:`stop` ends it and returns
    ``live.stop()``."""

    def __init__(self, live, scene: Scene, *, host: str = "127.0.0.1", port: int = 8765, fps: float = 25.0,
                 levers: dict | None = None, client_queue: int = 4, rate: float = protocol.RATE,
                 burst: int = protocol.BURST, poll: float | None = None, exit_at_end: bool = False,
                 refuse: str | None = None):
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise ValueError(f"port = {port!r} is out of range: allowed whole numbers in [0, 65535] (0: any free port)")
        if not isinstance(host, str) or not host:
            raise ValueError(f"host = {host!r}: allowed an address or host name to bind to, e.g. 127.0.0.1")
        self.live, self.scene = live, scene
        self.host, self.port = host, port
        self.levers = dict({"slew": 0.1, "boom": 0.1, "jib": 0.1, "winch": WINCH_FULL} if levers is None else levers)
        self.fps = float(fps)
        self.poll = float(poll) if poll is not None else min(0.01, 0.25 / self.fps)
        self.pump_error = None
        self.exit_at_end = bool(exit_at_end)
        self.refuse = refuse
        self._client_queue, self._rate, self._burst = int(client_queue), float(rate), int(burst)
        self.clients: set = set()
        self.seq = 0
        self.last = None
        self.errors = 0
        self._lever_owner: dict = {}
        self._server = None
        self._thread = None
        self._loop = None               # the event loop, while serving
        self._results = None
        self._drained = False           # (the loop's) every frame of the ended run published
        self._hello = dumps({**scene.hello(), "fps": self.fps,
                             "levers": {k: {"full": v, "unit": protocol.LEVER_UNITS[k]} for k, v in self.levers.items()},
                             "limits": {"max_message_bytes": protocol.MAX_MESSAGE_BYTES, "rate": self._rate,
                                        "burst": self._burst}})
        self.app = self._make_app()

    # -- the app ---------------------------------------------------------------------------
    def _make_app(self):
        from starlette.applications import Starlette
        from starlette.responses import FileResponse, JSONResponse
        from starlette.routing import Mount, Route, WebSocketRoute
        from starlette.staticfiles import StaticFiles

        async def index(request):
            return FileResponse(STATIC / "index.html")

        async def state(request):
            return JSONResponse({"clients": len(self.clients), "seq": self.seq, "errors": self.errors,
                                 "pump_error": self.pump_error,
                                 "stats": _jsonable(self.live.stats())})

        @contextlib.asynccontextmanager
        async def lifespan(app):
            loop = self._loop = asyncio.get_running_loop()
            # a serving of its own (a second start(), or a new run in ``live``): nothing
            # of the last one's end carries over, its last frame is not this run's
            self._drained, self.pump_error, self.last = False, None, None
            halt = threading.Event()
            feeder = threading.Thread(target=self._feed, args=(loop, halt), name="osom-live-pump", daemon=True)
            feeder.start()
            task = loop.create_task(self._watch_end())
            try:
                yield
            finally:
                task.cancel()
                with contextlib.suppress(asyncio.CancelledError):
                    await task
                halt.set()
                # in a worker thread: the loop goes on (other tasks, callbacks) while
                # the pump finishes the frame it is encoding (at most 5 s)
                await asyncio.to_thread(feeder.join, 5.0)

        from starlette.middleware import Middleware
        from starlette.middleware.trustedhost import TrustedHostMiddleware
        middleware = []
        if _loopback(self.host):
            # bound to this machine: only its own names in the Host header (a DNS-rebinding
            # page of another site would send its own)
            middleware.append(Middleware(TrustedHostMiddleware, allowed_hosts=["127.0.0.1", "localhost", "::1",
                                                                              self.host]))
        return Starlette(routes=[Route("/", index), Route("/state", state), WebSocketRoute("/ws", self._ws),
                                 Mount("/static", StaticFiles(directory=STATIC), name="static")],
                         middleware=middleware, lifespan=lifespan)

    #: how long the pump thread waits in one ``frames`` call before it looks at ``halt``
    _FEED_WAIT = 0.25

    def _feed(self, loop, halt: threading.Event) -> None:
        """The pump (a thread of its own): waits in ``live.frames`` (woken by each frame the
        run publishes), encodes each frame once and hands it to the event loop
        (:meth:`_publish`).  A ``frames`` that returns without waiting (a run that has ended,
        or a stand-in that does not wait) is called again ``poll`` s later.  A ``frames``
        call begun after the run ended yields all it has left: once it returns, the pump
        tells the loop that every frame is published (:meth:`_drain`, queued behind the
        last :meth:`_publish`), which :meth:`_watch_end` waits for."""
        while not halt.is_set():
            t_call = time.monotonic()
            ended = not getattr(self.live, "running", True)
            try:
                for f in self.live.frames(timeout=self._FEED_WAIT):
                    self.seq += 1
                    msg = dumps(self.scene.frame(f, self.seq, self.live))
                    if not _tell(loop, self._publish, msg) or halt.is_set():
                        return
            except Exception as e:      # the run was stopped under the server: serve what there is
                self.pump_error = f"{type(e).__name__}: {e}"
                _tell(loop, self._drain)
                return
            if ended:
                _tell(loop, self._drain)
                return
            if time.monotonic() - t_call < 0.5 * self._FEED_WAIT:
                halt.wait(self.poll)

    def _publish(self, msg: str) -> None:
        """In the event loop: the latest frame, to every connected browser."""
        self.last = msg
        for c in tuple(self.clients):
            c.push(msg)

    def _drain(self) -> None:
        """In the event loop, behind the pump's last :meth:`_publish`: nothing more to come."""
        self._drained = True

    #: how long (s) after the run's end the server waits at most for the pump and the
    #: browsers to have every frame (a stalled pump or browser cannot hold it longer)
    _END_WAIT = 3.0

    async def _watch_end(self):
        """With ``exit_at_end``: once the run has ended (t_end, a failure, a replay's end),
        stop serving when the pump has published every frame the run made and each browser
        has been sent its frames (or has gone), at most :attr:`_END_WAIT` s later."""
        ended = None
        while True:
            if self.exit_at_end and self._server is not None and not getattr(self.live, "running", True):
                ended = ended or time.monotonic()
                sent = self._drained and all(not c.frames and not c.sending for c in self.clients)
                if (sent or time.monotonic() - ended > self._END_WAIT) and not self._server.should_exit:
                    for c in tuple(self.clients):     # the page says so rather than reconnecting
                        c.reply({"type": "ended", "t": self._end_time()})
                    await asyncio.sleep(self.poll)
                    self._server.should_exit = True
            await asyncio.sleep(self.poll)

    async def _ws(self, ws):
        origin = ws.headers.get("origin")
        if origin is not None and urlsplit(origin).netloc != ws.headers.get("host"):
            # a page of another site in the operator's browser may not drive the crane
            await ws.close(code=1008)
            return
        await ws.accept()
        client = _Client(ws, self._client_queue, self._rate, self._burst)
        client.replies.append(self._hello)
        client.replies.append(dumps(self._state()))
        if self.last is not None:
            client.frames.append(self.last)
        client.event.set()
        self.clients.add(client)
        sender = asyncio.get_running_loop().create_task(self._send(client))
        try:
            while True:
                m = await ws.receive()
                if m["type"] == "websocket.disconnect":
                    break
                self._message(client, m.get("text") if m.get("text") is not None else m.get("bytes", b""))
        except Exception:               # the connection broke: this client only
            pass
        finally:
            self.clients.discard(client)
            sender.cancel()
            for lever, owner in list(self._lever_owner.items()):
                if owner is client:     # a browser gone with a lever held: release it
                    del self._lever_owner[lever]
                    with contextlib.suppress(Exception):
                        self.live.set_lever(lever, 0.0)

    async def _send(self, client):
        try:
            while True:
                await client.event.wait()
                client.event.clear()
                while client.replies or client.frames:
                    msg = client.replies.popleft() if client.replies else client.frames.popleft()
                    client.sending = True
                    await client.ws.send_text(msg)
                    client.sending = False
        except Exception:               # the socket closed: what it had is dropped
            client.frames.clear()
            client.sending = False

    def _message(self, client, data) -> None:
        if not client.limit.take():
            self.errors += 1
            client.reply({"type": "error", "error": f"rate limit: more than {self._rate:g} messages a second "
                                                    f"(bursts of {self._burst}); message dropped"})
            return
        try:
            cmd = parse(data, self.levers)
        except ProtocolError as e:
            self.errors += 1
            client.reply({"type": "error", "error": str(e)})
            return
        if self.refuse is not None and cmd["cmd"] not in _CLOCK:
            self.errors += 1
            client.reply({"type": "error", "cmd": cmd["cmd"], "error": f"{cmd['cmd']} refused: {self.refuse}"})
            return
        try:
            done = self.apply(cmd, client)
        except AttributeError as e:
            self.errors += 1
            client.reply({"type": "error", "cmd": cmd["cmd"],
                          "error": f"{cmd['cmd']} is not available in this osom's Live ({e})"})
            return
        except (ValueError, RuntimeError, TypeError) as e:
            self.errors += 1
            client.reply({"type": "error", "cmd": cmd["cmd"], "error": str(e)})
            return
        if done is False:
            self.errors += 1
            client.reply({"type": "error", "cmd": cmd["cmd"],
                          "error": f"{cmd['cmd']} refused by the run" + (" (the e-stop is on)" if self._estop() else "")})
            return
        client.reply({"type": "ack", "cmd": cmd["cmd"]})
        if cmd["cmd"] in _STATE_CMDS:       # every page shows the run's e-stop and pause as they are
            state = self._state()
            for c in tuple(self.clients):
                c.reply(state)

    def _stats(self) -> dict:
        """The run's ``stats()``, {} for a stand-in without them."""
        try:
            return self.live.stats()
        except Exception:
            return {}

    def _state(self) -> dict:
        """The run's e-stop and pause as they stand (``state`` message; False for a stand-in
        without ``stats``)."""
        st = self._stats()
        # seq: the last frame encoded when this was read; a frame of that number or lower,
        # still queued behind this message, carries an older state and is not to override it
        return {"type": "state", "estop": bool(st.get("estop", False)), "paused": bool(st.get("paused", False)),
                "seq": self.seq}

    def _end_time(self):
        """The simulated time (s) the run ended at, None when the stand-in does not say."""
        t = self._stats().get("t")
        return None if t is None else float(t)

    def _estop(self) -> bool:
        return bool(self._stats().get("estop", False))

    def apply(self, cmd: dict, client=None):
        """Carry out a checked command on the Live run (the contract's methods); what the
        method returns (False: refused)."""
        live, c = self.live, cmd["cmd"]
        if c == "lever":
            done = live.set_lever(cmd["name"], cmd["value"])
            if cmd["value"] != 0.0 and done is not False:
                self._lever_owner[cmd["name"]] = client
            else:
                self._lever_owner.pop(cmd["name"], None)
            return done
        if c == "estop":
            return live.estop(cmd["on"])
        if c == "sea":
            return live.set_sea(**{k: v for k, v in cmd.items() if k != "cmd"})
        if c == "dp":
            return live.set_dp(**{k: v for k, v in cmd.items() if k != "cmd"})
        return getattr(live, c)()

    # -- running -----------------------------------------------------------------------------
    def _config(self):
        import uvicorn
        return uvicorn.Server(uvicorn.Config(self.app, host=self.host, port=self.port, log_level="warning",
                                             ws_max_size=WS_MAX_SIZE, lifespan="on"))

    @property
    def sockets(self) -> list:
        """The listening sockets' addresses (host, port, ...)."""
        if self._server is None or not getattr(self._server, "servers", None):
            return []
        return [s.getsockname() for srv in self._server.servers for s in srv.sockets]

    @property
    def url(self) -> str:
        """The page's address."""
        socks = self.sockets
        port = socks[0][1] if socks else self.port
        host = self.host if ":" not in self.host else f"[{self.host}]"
        return f"http://{host}:{port}/"

    def start(self, timeout: float = 30.0) -> "LiveServer":
        """Serve in a thread of its own; returns once the socket listens.  Again after the
        server has stopped (``exit_at_end``): a serving of its own, of ``live`` as it is then
        (a new run put there, say), which starts from no frame and waits for its own pump."""
        self._server = self._config()
        self._thread = threading.Thread(target=self._server.run, name="osom-live-server", daemon=True)
        self._thread.start()
        deadline = time.monotonic() + timeout
        while not self._server.started:
            if not self._thread.is_alive():
                self._thread.join()
                raise OSError(f"the live server could not listen on {self.host}:{self.port} (see the log above; a port "
                              "in use? port 0, osom live --port 0, takes a free one)")
            if time.monotonic() > deadline:
                raise TimeoutError(f"the live server did not start within {timeout:g} s")
            time.sleep(0.02)
        socks = self.sockets
        if self.port == 0 and socks:        # the port the system chose, kept for url after the end
            self.port = socks[0][1]
        return self

    def wait(self) -> None:
        """Block until the server stops (the run's end with ``exit_at_end``, or :meth:`stop`
        from another thread); Ctrl-C raises KeyboardInterrupt here."""
        while self._thread is not None and self._thread.is_alive():
            self._thread.join(0.2)

    def stop(self):
        """Stop serving and stop the Live run; its Results (``live.stop()``)."""
        if self._server is not None:
            self._server.should_exit = True
            if self._thread is not None:
                self._thread.join(30.0)
        if self._results is None:
            self._results = self.live.stop()
        return self._results

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if exc[0] is None:
            self.stop()
            return False
        try:                            # leaving on an exception: that one is the user's to see
            self.stop()
        except Exception as e:
            # the run's own failure (a SolverError with its Results) rides along, not over it
            exc[1].add_note(f"and stopping the live server raised {type(e).__name__}: {e}")
        return False

    def _repr_html_(self) -> str:
        return f'<a href="{self.url}" target="_blank">osom live: {self.scene.case_name} at {self.url}</a>'


def _loopback(host: str) -> bool:
    import ipaddress
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _jsonable(d: dict) -> dict:
    return {k: (v if not isinstance(v, float) or v == v and abs(v) != float("inf") else None) for k, v in d.items()}


def open_session(case, *, host: str = "127.0.0.1", port: int = 8765, speed: float = 1.0, fps: float = 25.0,
                 t_end: float | None = None, paused: bool = False, record=None, **kw) -> LiveServer:
    """A Simulator of ``case``, its scene, its Live run and the server (not yet serving).
    With ``t_end`` the run ends there and the server stops serving once the browsers have
    been sent the run's last frame (``exit_at_end``); with ``record`` (a path prefix) the
    session is recorded as ``Simulator.live(record=PREFIX)`` records, the page's signals
    in its frames, so that :func:`open_replay` (``osom live --replay PREFIX``) shows the
    same panels; other keywords go to :class:`LiveServer`."""

    from ..simulator import Simulator
    sim = Simulator(case)
    scene = Scene(sim)
    live = sim.live(speed=speed, fps=fps, signals=scene.signals, t_end=math.inf if t_end is None else t_end,
                    paused=paused, record=record)
    kw.setdefault("exit_at_end", t_end is not None)
    try:
        return LiveServer(live, scene, host=host, port=port, fps=fps, levers=lever_scales(case, sim.input_names), **kw)
    except BaseException:
        live.stop()
        raise


def open_replay(prefix, *, host: str = "127.0.0.1", port: int = 8765, speed: float = 1.0, fps: float = 25.0,
                **kw) -> LiveServer:
    """A recorded live session (``Simulator.live(record=PREFIX)``) served to browsers as a
    live one is: :func:`osom.live.replay` of PREFIX at ``speed`` and ``fps``, the scene of
    the case its provenance names (``Case.from_provenance(PREFIX.csv)``: the meshes; the
    panels and the wire as far as the recording's signals carry them).  Pause, resume and
    step work; levers, e-stop, sea and DP are refused (a recording cannot be steered).  The
    server stops serving at the recording's end (``exit_at_end``).  The carpet shows the
    sea the run had (PREFIX.sea: its ``set_sea`` changes, ramps included); a recording of
    format 1, made before the sea was kept, shows the case's sea."""
    from ..live import replay
    from ..model import Case
    from ..simulator import Simulator
    prefix = str(prefix)
    for ext in (".frames", ".csv"):
        if not Path(prefix + ext).is_file():
            raise ValueError(f"replay: {prefix + ext} not found (PREFIX is the prefix given to "
                             "Simulator.live(record=PREFIX): PREFIX.frames and PREFIX.csv)")
    from .. import provenance
    prov = provenance.load(prefix + ".csv")
    # a live run's t_end is often unbounded (inf), which a case does not take: the case's own then
    run = {k: v for k, v in (prov.get("run") or {}).items()
           if not (k in ("t_end", "dt_out") and not (isinstance(v, (int, float)) and math.isfinite(v)))}
    case = Case.from_provenance({**prov, "run": run})
    rep = replay(prefix, speed=speed, fps=fps)
    try:
        sim = Simulator(case)
        scene = Scene(sim, available=rep.signals)
        if tuple(scene.bodies) != rep.bodies:
            raise ValueError(f"replay: {prefix}.frames has the bodies {list(rep.bodies)}, the case its provenance "
                             f"names has {list(scene.bodies)}")
        kw.setdefault("exit_at_end", True)
        return LiveServer(rep, scene, host=host, port=port, fps=fps, levers=lever_scales(case, sim.input_names),
                          refuse=f"this is a replay of the recording {prefix}, which cannot be steered "
                                 "(pause, resume and step work)", **kw)
    except BaseException:
        rep.stop()
        raise


def start(case, **kw) -> LiveServer:
    """Start a live session of ``case`` in a background thread (see :func:`open_session`'s
    keywords); ``.url`` is the page, ``.stop()`` ends it and returns the Results."""
    return _started(open_session(case, **kw))


def _started(srv):
    """srv started, or stopped (its run and thread ended) when starting fails."""
    try:
        return srv.start()
    except BaseException:
        srv.stop()
        raise


def serve(case, **kw):
    """Serve a live session of ``case`` until Ctrl-C; the Results."""
    return _serve(start(case, **kw))


def serve_replay(prefix, **kw):
    """Serve the recording ``prefix`` (:func:`open_replay`) until its end or Ctrl-C; the
    recorded Results."""
    return _serve(_started(open_replay(prefix, **kw)), f"replay of {prefix}: ")


def _serve(srv, what: str = ""):
    print(f"osom live: {what}{srv.scene.case_name} at {srv.url} (Ctrl-C stops); levers: "
          f"{', '.join(srv.levers) or 'none (the case has no crane controllers or winch speed input)'}", flush=True)
    try:
        srv.wait()
    except KeyboardInterrupt:
        pass
    return srv.stop()
