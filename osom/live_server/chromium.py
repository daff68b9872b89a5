"""Headless Chromium (Debian's ``chromium`` and ``chromedriver``) driven by Selenium, as the
browser tests, ``benchmarks/bench_live.py --browser`` and ``scripts/live_screenshot.py`` open
``osom live``'s page: software WebGL (SwiftShader), no sandbox (containers), timers not
throttled in the background.  Needs ``selenium`` (the ``test`` extra)."""
from __future__ import annotations

import shutil

__all__ = ["paths", "open_chromium"]


def paths() -> tuple:
    """(chromium, chromedriver): their paths, None where not installed."""
    return shutil.which("chromium") or shutil.which("chromium-browser"), shutil.which("chromedriver")


def open_chromium(width: int = 1000, height: int = 560, extra=(), gpu: bool = False):
    """A headless Chromium WebDriver with a ``width`` x ``height`` window; ``extra``: more
    command-line switches; ``gpu``: composite on the GPU process, SwiftShader standing in
    for the GPU (no ``--disable-gpu``: the page's WebGL frames go to the compositor as
    textures, as in an operator's browser with a GPU, rather than read back for a software
    compositor).  RuntimeError when chromium or chromedriver is missing."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    chromium, driver = paths()
    if not (chromium and driver):
        raise RuntimeError("headless Chromium needs chromium and chromedriver (apt-get install chromium chromium-driver)")
    o = webdriver.ChromeOptions()
    compositing = ("--use-gl=angle", "--ignore-gpu-blocklist") if gpu else ("--disable-gpu",)
    for a in ("--headless=new", "--no-sandbox", *compositing, "--use-angle=swiftshader",
              "--enable-unsafe-swiftshader", f"--window-size={width},{height}", "--disable-dev-shm-usage",
              "--disable-background-timer-throttling", "--disable-renderer-backgrounding", *extra):
        o.add_argument(a)
    o.binary_location = chromium
    return webdriver.Chrome(service=Service(driver), options=o)
