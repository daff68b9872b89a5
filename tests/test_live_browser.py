"""osom live in a real browser: headless Chromium (Debian's chromium, chromium-driver) by Selenium.

The page loads, the scene renders (a screenshot that is not blank, with the crane's pixels
where the poses put the crane, and moving when it slews), frames arrive at the requested
rate (counted in the page), a held arrow key slews the crane in the simulation (the slew
angle in the run's Results grows).  Skipped without chromium; the CI stage .ci/browser.sh
sets OSOM_REQUIRE_BROWSER=1, under which a missing browser fails instead.

Rendering is WebGL through SwiftShader (software), slow but exact enough: the crane is
orange (osom.live_server.scene.COLOURS), which no other part of the scene is."""
from __future__ import annotations

import io
import math
import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

import osom
import osom.live_server  # noqa: F401  (a subpackage osom does not import itself)

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
REQUIRED = os.environ.get("OSOM_REQUIRE_BROWSER") == "1"


def _need(ok: bool, why: str):
    if not ok:
        if REQUIRED:
            pytest.fail(f"OSOM_REQUIRE_BROWSER=1 but {why}")
        pytest.skip(why)


def test_browser_is_there_when_ci_requires_it():
    """In .ci/browser.sh's stage these tests must run, not skip (and the stage is wired)."""
    ci = Path(__file__).resolve().parents[1] / ".ci"
    if ci.is_dir():
        assert "bash .ci/browser.sh" in (ci / "run").read_text()
        assert "OSOM_REQUIRE_BROWSER=1" in (ci / "browser.sh").read_text()
    if not REQUIRED:
        pytest.skip("only in the CI stage .ci/browser.sh (OSOM_REQUIRE_BROWSER=1)")
    assert CHROMIUM and DRIVER, "chromium and chromedriver must be installed (apt-get install chromium chromium-driver)"
    import selenium  # noqa: F401


@pytest.fixture(scope="module")
def browser():
    _need(bool(CHROMIUM and DRIVER), "no chromium/chromedriver (apt-get install chromium chromium-driver)")
    try:
        import selenium  # noqa: F401
    except ImportError:
        _need(False, "no selenium (pip install selenium)")
    pytest.importorskip("starlette") if not REQUIRED else None
    from osom.live_server.chromium import open_chromium
    d = open_chromium(1000, 560)
    yield d
    d.quit()


def _open(browser, srv, timeout=30.0):
    browser.get(srv.url)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if browser.execute_script("return window.osom && osom.frames > 3"):
            return
        time.sleep(0.1)
    raise AssertionError(f"no frames in the page after {timeout:g} s: "
                         f"{browser.execute_script('return window.osom && [osom.connected, osom.errors]')}")


def _crane_pixels(browser):
    """(count, centroid x, y) of the crane's orange pixels in a screenshot of the 3D view,
    and the screenshot as an (h, w, 3) array."""
    from PIL import Image
    canvas = browser.find_element("css selector", "#view canvas")
    img = np.asarray(Image.open(io.BytesIO(canvas.screenshot_as_png)).convert("RGB")).astype(int)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    # orange (0.95, 0.55, 0.05) under any light: red leads, green about half of it, no blue;
    # the payload (red), hull (grey), sea and sky (blue) all fail one of these
    m = (r > 90) & (g > 0.35 * r) & (g < 0.8 * r) & (b < 0.3 * r)
    ys, xs = np.nonzero(m)
    return len(xs), (xs.mean() if len(xs) else math.nan), (ys.mean() if len(xs) else math.nan), img


def _projected_crane(browser):
    """Where the page's camera puts the crane's mesh nodes (their centroid, canvas pixels)."""
    return browser.execute_script("""
        const v = new THREE.Vector3(), c = renderer.domElement; let n = 0, x = 0, y = 0;
        for (const name of ["vessel.column", "vessel.boom", "vessel.jib"]) {
          const m = bodies[name], p = m.geometry.attributes.position;
          for (let i = 0; i < p.count; i++) {
            v.fromBufferAttribute(p, i).applyMatrix4(m.matrixWorld).project(camera);
            x += (v.x + 1) / 2 * c.width; y += (1 - v.y) / 2 * c.height; n++;
          }
        }
        return [x / n, y / n];""")


@pytest.fixture(scope="module")
def srv():
    pytest.importorskip("starlette")
    # the sea form's test turns the sea to Hs 3.5 m beam-on, which rolls the crane vessel past
    # the model's 30 deg range (vessel.angle_limit) about 90 s into this module's run and
    # would end it; these tests are of the page, so the run goes on regardless
    s = osom.live_server.start(osom.cases.crane_operation(hs=2.5).with_params({"vessel.angle_limit": math.inf}),
                               port=0)
    yield s
    s.stop()


def test_page_loads_and_renders_the_scene(browser, srv):
    _open(browser, srv)
    assert browser.execute_script("return [osom.errors.length, THREE.REVISION, Object.keys(bodies).length]") == [0, "111", 6]
    n, cx, cy, img = _crane_pixels(browser)
    # not blank: the sky, the sea, the hull and the crane make many colours
    assert len(np.unique(img.reshape(-1, 3) // 16, axis=0)) > 20
    assert n > 200, f"{n} crane pixels"
    # the crane is drawn where the poses put it: its pixels' centroid within 40 px (of a
    # 660 px wide view) of the projection of its mesh nodes (their centroid is not the
    # pixels' one: nearer parts cover more pixels)
    px, py = _projected_crane(browser)
    assert math.hypot(cx - px, cy - py) < 40, ((cx, cy), (px, py))
    labels = browser.find_element("id", "panels").text
    for what in ("JOINT ANGLES", "HOOK LOAD", "PRESSURES", "DP EXCURSION", "dp_position", "≤ 2.000 m"):
        assert what in labels, what
    assert "ArrowRight" in browser.find_element("id", "keys").text


def test_frames_arrive_at_the_requested_rate(browser, srv):
    """25 frames per simulated second at 1x: 25 a wall second, counted by the page over 4 s;
    within 15 % (a loaded machine delays single frames; the solver's schedule is absolute,
    so the count over seconds stays)."""
    _open(browser, srv)
    n0, w0 = browser.execute_script("return [osom.frames, performance.now()]")
    time.sleep(4.0)
    n1, w1 = browser.execute_script("return [osom.frames, performance.now()]")
    rate = (n1 - n0) / ((w1 - w0) / 1000.0)
    assert rate == pytest.approx(25.0, rel=0.15), rate


def test_the_page_reconnects_and_resumes(browser, srv):
    """The page's WebSocket dropped (closed under it): it reconnects within a few seconds, gets
    the scene again and goes on with the run's latest frames (simulated time moved on)."""
    _open(browser, srv)
    h0, t0 = browser.execute_script("const r = [osom.hellos, osom.last.t]; ws.close(); return r")
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline:
        ok, t1 = browser.execute_script("return [osom.connected && osom.last.t > %r + 1.0, osom.last.t]" % t0)
        if ok:
            break
        time.sleep(0.1)
    assert ok, (t0, t1)
    assert browser.execute_script("return [osom.hellos, Object.keys(bodies).length]") == [h0 + 1, 6]


def test_a_gamepad_moves_the_levers_and_its_button_is_the_estop(browser, srv):
    """The Gamepad API, with a stand-in pad (navigator.getGamepads replaced in the page): the
    left stick right moves the slew lever to its full scale, back to the centre releases it;
    button 0 sends the e-stop: the run's Live reports it on (stats()["estop"]) and goes on;
    pressed again, it releases."""
    _open(browser, srv)
    browser.execute_script("""
        window.fakePad = {id: "stand-in pad", axes: [0, 0, 0, 0], buttons: [{pressed: false}]};
        navigator.getGamepads = () => [window.fakePad];""")

    def wait(js, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            v = browser.execute_script("return " + js)
            if v:
                return v
            time.sleep(0.05)
        raise AssertionError(js)

    full = browser.execute_script("return levers.slew.full")
    browser.execute_script("fakePad.axes[0] = 1.0")
    wait(f"leverValue.slew === {full}")
    assert "stand-in pad" in browser.find_element("id", "gamepad").text
    browser.execute_script("fakePad.axes[0] = 0.05")          # inside the dead zone
    wait("leverValue.slew === 0")
    n_err = browser.execute_script("return osom.errors.length")

    def live_estop(on, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and srv.live.stats()["estop"] != on:
            time.sleep(0.05)
        return srv.live.stats()["estop"]

    browser.execute_script("fakePad.buttons[0].pressed = true")
    wait("osom.estop === true")
    assert live_estop(True) is True and srv.live.running
    browser.execute_script("fakePad.buttons[0].pressed = false")
    time.sleep(0.3)
    browser.execute_script("fakePad.buttons[0].pressed = true")        # a second press releases
    wait("osom.estop === false")
    assert live_estop(False) is False and srv.live.running
    browser.execute_script("fakePad.buttons[0].pressed = false")
    assert browser.execute_script("return osom.errors.length") == n_err, browser.execute_script("return osom.errors")


def test_the_sea_and_dp_forms_send_their_commands(browser, srv):
    """Typing into the set-point fields moves no lever ('d' is slew right elsewhere); Set
    sends the sea command with the heading in rad, and the run's Live takes it (its log of
    sea changes has the new Hs and heading)."""
    _open(browser, srv)
    box = browser.find_element("id", "sea_hs")
    box.send_keys("d")
    time.sleep(0.3)
    assert browser.execute_script("return leverValue.slew || 0") == 0
    box.clear()
    box.send_keys("3.5")
    browser.find_element("id", "sea_heading").send_keys("90")
    n = browser.execute_script("""const send = ws.send.bind(ws);
        ws.send = m => { window.lastSent = m; send(m); }; return osom.sent""")
    browser.find_element("id", "sea_apply").click()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not srv.live._sea_log:
        time.sleep(0.05)
    assert srv.live._sea_log, browser.execute_script("return osom.errors")
    change = srv.live._sea_log[-1]
    assert change["hs"] == 3.5 and change["heading"] == pytest.approx(math.pi / 2, rel=1e-12)
    assert browser.execute_script("return osom.sent") == n + 1
    sent = browser.execute_script("return JSON.parse(window.lastSent)")
    assert sent == {"cmd": "sea", "hs": 3.5, "heading": pytest.approx(math.pi / 2, rel=1e-12)}


def test_a_key_press_slews_the_crane(browser):
    """ArrowRight held until the streamed slew angle has grown by 0.25 rad (and the crane's
    projection by 16 px): the slew lever at
    +v_max (0.1 rad/s) moves the slew reference, so the slew angle q1 in the run's Results
    grows (at least 0.1 rad asked between the two frames read) and the crane's pixels move
    by the projected nodes' shift."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys
    s = osom.live_server.start(osom.cases.crane_operation(hs=2.5), port=0)
    try:
        _open(browser, s)
        # the page's camera halfway to the crane column along its own line of sight (the
        # page's view, 95 m away, makes the crane small: a 0.25 rad slew moved the projection
        # by 7-9 px, about as much as the vessel's own motion did)
        browser.execute_script("const t = osom.view; camera.position.set(t.x - 35, t.y + 25, t.z + 19);"
                               "controls.target.copy(t); controls.update(); redraw = true;")
        time.sleep(0.5)
        t0, q0 = browser.execute_script("return [osom.last.t, osom.last.sig['vessel.q1']]")
        n0, x0, y0, _ = _crane_pixels(browser)
        p0 = _projected_crane(browser)
        body = browser.find_element("tag name", "body")
        ActionChains(browser).key_down(Keys.ARROW_RIGHT, body).perform()
        # held until the streamed slew angle has grown by 0.25 rad and the projected crane has
        # moved by 16 px (twice the 8 px asserted below, which the vessel's own motion in the
        # sea can undo in part after the key is released), measured in the run's slew and the
        # page's camera, not in wall seconds (on a loaded machine the run falls behind the
        # clock), at most 30 s
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            if (browser.execute_script("return osom.last.sig['vessel.q1']") - q0 > 0.25
                    and np.hypot(*np.subtract(_projected_crane(browser), p0)) > 16.0):
                break
            time.sleep(0.1)
        ActionChains(browser).key_up(Keys.ARROW_RIGHT, body).perform()
        time.sleep(2.0)
        t1 = browser.execute_script("return osom.last.t")
        n1, x1, y1, _ = _crane_pixels(browser)
        p1 = _projected_crane(browser)
        assert "lever" in browser.execute_script("return osom.acks")
    finally:
        res = s.stop()
    q = res["vessel.q1"]
    t = res.t
    q_before = q[np.searchsorted(t, t0)]
    q_after = q[min(np.searchsorted(t, t1), len(t) - 1)]
    assert q_before == pytest.approx(q0, abs=1e-4)
    assert q_after - q_before > 0.1, (q_before, q_after)
    # the crane's pixels move as the poses move it: the pixels' centroid shifts by the
    # shift of the projected nodes' centroid, within half of it plus 3 px
    dp, dx = np.subtract(p1, p0), np.array([x1 - x0, y1 - y0])
    assert n1 > 100 and np.hypot(*dp) > 8, dp
    assert np.hypot(*(dx - dp)) < 0.5 * np.hypot(*dp) + 3, (dx, dp)


# counts, in the page, its WebGL draws and the frames it applies to the scene (wrapping the
# page's own renderer.render and applyFrame, so the counting is the same on any version)
_COUNT = """
if (!window.drawn) {
  window.drawn = {renders: 0, applied: 0, seq: null};
  const r0 = renderer.render.bind(renderer), a0 = window.applyFrame;
  renderer.render = (s, c) => { window.drawn.renders++; r0(s, c); };
  window.applyFrame = f => { window.drawn.applied++; window.drawn.seq = f.seq; a0(f); };
}
return [drawn.renders, drawn.applied];
"""
# resolves after n animation frames with the page's state then
_AFTER_FRAMES = """
const n = arguments[0], done = arguments[arguments.length - 1];
let k = 0;
(function f() { if (++k > n) done([drawn.renders, drawn.applied, drawn.seq, osom.frames, osom.last.seq]); else requestAnimationFrame(f); })();
"""


def test_the_page_draws_the_latest_frame_only_and_nothing_while_nothing_changes(browser, srv):
    """The page draws in its animation frames: each draws the latest frame received since the
    one before, if any, and nothing when nothing changed (issue 20's latency: software WebGL
    holds the page up while it draws, the frames' delivery with it).  Run paused: over 10
    animation frames, no draw but for a frame applied (at most the one under way at the
    pause).  Then the page, held busy (it sends 3 single steps, then
    makes synchronous requests to /state until the server has sent their frames), receives
    the 3 frames at once and applies only the last (the page before drew at every animation frame and applied every
    frame it received)."""
    _open(browser, srv)
    srv.live.pause()
    try:
        browser.set_script_timeout(60)
        browser.execute_script(_COUNT)
        # the page has the server's last frame, drawn
        deadline = time.monotonic() + 30.0
        while browser.execute_script("return osom.last.seq") != srv.seq and time.monotonic() < deadline:
            time.sleep(0.05)
        r0, a0, _, f0, _ = browser.execute_async_script(_AFTER_FRAMES, 3)
        r1, a1, _, f1, _ = browser.execute_async_script(_AFTER_FRAMES, 10)
        # a draw only with a frame applied, and none of those but for frames received (the
        # frame under way at the pause may still come)
        assert r1 - r0 == a1 - a0 <= f1 - f0, ("drawn while nothing changed", r1 - r0, a1 - a0, f1 - f0)
        target = srv.seq + 3
        browser.execute_script("""
            window.held = false;
            setTimeout(() => {          // busy until the server has sent frame arguments[0]
              for (let k = 0; k < 3; k++) send({cmd: "step"});
              for (let i = 0, extra = 0; i < 100000 && extra < 2; i++) {
                const x = new XMLHttpRequest(); x.open("GET", "/state", false); x.send();
                if (JSON.parse(x.responseText).seq >= arguments[0]) extra++;
              }
              window.held = true;
            }, 0);""", target)
        deadline = time.monotonic() + 30.0
        while not browser.execute_script("return held && osom.frames > 0 && osom.last.seq === %d" % target):
            assert time.monotonic() < deadline, "the page did not get the 3 frames"
            time.sleep(0.05)
        r2, a2, seq, f2, _ = browser.execute_async_script(_AFTER_FRAMES, 3)
        assert seq == target, "the latest frame is drawn"
        assert f2 - f1 >= 3 and a2 - a1 == 1, f"applied {a2 - a1} of the {f2 - f1} frames received at once"
        assert r2 - r1 == 1, f"{r2 - r1} draws for the one new frame"
    finally:
        srv.live.resume()
