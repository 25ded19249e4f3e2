"""A page loaded in a real headless browser (Debian's chromium) over the DevTools protocol: the
console errors and uncaught exceptions it raised, the requests it made beyond the file itself,
what a probe script found in its DOM, and a screenshot. WebGL runs on SwiftShader (software), so
plotly's 3-D canvas draws without a GPU."""

from __future__ import annotations

import base64
import json
import re
import shutil
import subprocess
import tempfile
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

#: The plotly figures of the page: every 3-D scene's WebGL canvas with its drawn size (px),
#: whether it holds a WebGL context, and whether plotly gave up on WebGL.
PLOTLY_PROBE = """JSON.stringify({
  plots: document.querySelectorAll('.js-plotly-plot').length,
  canvases: Array.from(document.querySelectorAll('.js-plotly-plot .gl-container canvas')).map(c => ({
      width: c.width, height: c.height, rect: (r => [r.left, r.top, r.width, r.height])(c.getBoundingClientRect()),
      webgl: !!(c.getContext('webgl') || c.getContext('experimental-webgl') || c.getContext('webgl2'))})),
  no_webgl: document.body.innerText.includes('WebGL is not supported'),
  sliders: document.querySelectorAll('.js-plotly-plot .slider-container').length
})"""


def distinct_colours(png: bytes, rect: list[float], inner: float = 0.5) -> int:
    """Distinct colours of the screenshot ``png`` in the middle ``inner`` share of ``rect``
    (left, top, width, height in px): a WebGL canvas that drew nothing is one flat colour."""
    import io

    from PIL import Image  # matplotlib's dependency

    img = Image.open(io.BytesIO(png)).convert("RGB")
    x, y, w, h = rect
    box = (int(x + w * (1 - inner) / 2), int(y + h * (1 - inner) / 2), int(x + w * (1 + inner) / 2),
           int(y + h * (1 + inner) / 2))
    return len(np.unique(np.asarray(img.crop(box)).reshape(-1, 3), axis=0))


@dataclass
class PageLoad:
    errors: list[str] = field(default_factory=list)     #: console.error calls, uncaught exceptions, error log entries
    requests: list[str] = field(default_factory=list)   #: URLs requested other than file:, data:, blob:, about:
    probe: dict[str, Any] = field(default_factory=dict)  #: the probe script's result
    screenshot: bytes = b""                               #: PNG of the viewport


class _Session:
    def __init__(self, ws_url: str) -> None:
        import websocket  # the test dependency websocket-client

        self.ws = websocket.create_connection(ws_url, timeout=60)
        self.next_id = 0
        self.events: list[dict] = []

    def call(self, method: str, **params: Any) -> dict:
        self.next_id += 1
        my_id = self.next_id
        self.ws.send(json.dumps({"id": my_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == my_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def close(self) -> None:
        self.ws.close()


def _devtools_port(proc: subprocess.Popen, profile: Path, wait_s: float = 60.0) -> int:
    # Chromium writes its port into the profile folder once it listens.
    deadline = time.monotonic() + wait_s
    marker = profile / "DevToolsActivePort"
    while time.monotonic() < deadline:
        if marker.exists() and marker.read_text().strip():
            return int(marker.read_text().split()[0])
        if proc.poll() is not None:
            raise RuntimeError(f"chromium exited with status {proc.returncode}")
        time.sleep(0.1)
    raise RuntimeError("chromium did not open its DevTools port")


def load_page(path: Path, probe: str = PLOTLY_PROBE, ready: str = "canvases", width: int = 1250,
              height: int = 1000, wait_s: float = 90.0, before_screenshot: str | None = None) -> PageLoad:
    """Opens ``path`` (file://), waits for the load event and then until the probe's ``ready``
    entry is non-empty (at most ``wait_s`` s: a bound on the wait, not a timing check), and
    collects what :class:`PageLoad` holds; ``before_screenshot`` is a script run just before
    the screenshot (to scroll, or to press one of the page's buttons)."""
    if CHROMIUM is None:
        raise RuntimeError("chromium is not installed (scripts/bootstrap.sh installs it)")
    profile = Path(tempfile.mkdtemp(prefix="taskgrasp-chromium-"))
    proc = subprocess.Popen(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--use-gl=angle", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--no-first-run", "--no-default-browser-check",
         f"--user-data-dir={profile}", "--remote-debugging-port=0", f"--window-size={width},{height}",
         "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    out = PageLoad()
    try:
        port = _devtools_port(proc, profile)
        targets = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=30).read())
        page = next(t for t in targets if t.get("type") == "page")
        s = _Session(page["webSocketDebuggerUrl"])
        try:
            for domain in ("Page", "Runtime", "Log", "Network"):
                s.call(f"{domain}.enable")
            s.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                   mobile=False)
            s.call("Page.navigate", url=path.resolve().as_uri())
            deadline = time.monotonic() + wait_s
            loaded = False
            while time.monotonic() < deadline:
                r = s.call("Runtime.evaluate", expression="document.readyState", returnByValue=True)
                loaded = r["result"].get("value") == "complete"
                if loaded:
                    got = s.call("Runtime.evaluate", expression=probe, returnByValue=True)["result"].get("value")
                    out.probe = json.loads(got) if isinstance(got, str) else {}
                    if out.probe.get(ready):
                        break
                time.sleep(0.25)
            if before_screenshot is not None:
                s.call("Runtime.evaluate", expression=before_screenshot)
                time.sleep(1.0)  # let the page redraw
            shot = s.call("Page.captureScreenshot", format="png")
            out.screenshot = base64.b64decode(shot["data"])
            # Events that arrived while waiting on the calls above.
            for ev in s.events:
                m, p = ev.get("method"), ev.get("params", {})
                if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                    out.errors.append("console." + p["type"] + ": " + " ".join(
                        str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
                elif m == "Runtime.exceptionThrown":
                    d = p.get("exceptionDetails", {})
                    out.errors.append("uncaught: " + str(d.get("exception", {}).get("description") or d.get("text")))
                elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                    out.errors.append("log: " + p["entry"].get("text", ""))
                elif m == "Network.requestWillBeSent":
                    url = p.get("request", {}).get("url", "")
                    if not re.match(r"^(file|data|blob|about):", url):
                        out.requests.append(url)
        finally:
            s.close()
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)
    return out


def assert_drew_one_3d_plot(r: PageLoad) -> None:
    """The page raised no console error, fetched nothing (self-contained: plotly.js is in it),
    and its one plotly figure drew a WebGL canvas with something on it and has its slider."""
    assert r.errors == []
    assert r.requests == []
    assert r.probe["plots"] == 1 and r.probe["sliders"] == 1 and not r.probe["no_webgl"]
    (canvas,) = r.probe["canvases"]
    assert canvas["webgl"] and canvas["width"] > 0 and canvas["height"] > 0
    assert distinct_colours(r.screenshot, canvas["rect"]) > 50  # points, hands, axes drawn
