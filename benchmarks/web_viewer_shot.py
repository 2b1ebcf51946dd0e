"""Open a plan's Rerun recording in Rerun's web viewer in headless Chromium; take a screenshot.

The check of issue 13: ``orchard view PLAN --save FILE.rrd``, then ``rerun --serve-web
FILE.rrd`` (the web viewer and a gRPC proxy holding the recording), then Chromium
(Debian's ``chromium``, software rendering: SwiftShader via ANGLE, WebGL) driven over the
DevTools protocol: load the viewer, wait, move the time cursor, screenshot. It fails when
the screenshot is blank (one colour). Needs ``chromium`` on PATH and ``websocket-client``
(``orchard[bench]``).

    python benchmarks/web_viewer_shot.py PLAN_DIR --out docs/pictures/rerun_web_demo.png
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path

import numpy as np

TIMELINE = "plan"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _wait_http(url: str, timeout_s: float) -> None:
    end = time.monotonic() + timeout_s
    while True:
        try:
            with urllib.request.urlopen(url, timeout=2):
                return
        except OSError:
            if time.monotonic() > end:
                raise
            time.sleep(0.5)


class _Cdp:
    def __init__(self, ws_url: str) -> None:
        import websocket

        self.ws = websocket.create_connection(ws_url, timeout=120, suppress_origin=True)
        self.next_id = 0

    def call(self, method: str, **params: object) -> dict:
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})


def screenshot(
    rrd: Path, out: Path, wait_s: float, size: tuple[int, int], at_s: float | None
) -> dict:
    rerun = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("chromium is not installed (Debian: apt-get install chromium)")
    web, grpc, debug = _free_port(), _free_port(), _free_port()
    viewer = subprocess.Popen(
        [
            rerun,
            "--bind",
            "127.0.0.1",
            "--serve-web",
            "--web-viewer-port",
            str(web),
            "--port",
            str(grpc),
            str(rrd),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )  # fmt: skip  (own session: `rerun` is a wrapper that starts the viewer as a child)
    profile = tempfile.mkdtemp(prefix="orchard-chromium-")
    browser = None
    try:
        _wait_http(f"http://127.0.0.1:{web}/", 30)
        browser = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
             "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
             f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
             f"--remote-debugging-port={debug}", f"--remote-allow-origins=http://127.0.0.1:{debug}",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        )  # fmt: skip
        _wait_http(f"http://127.0.0.1:{debug}/json/version", 30)
        with urllib.request.urlopen(f"http://127.0.0.1:{debug}/json/list", timeout=5) as r:
            page = next(t for t in json.load(r) if t["type"] == "page")
        cdp = _Cdp(page["webSocketDebuggerUrl"])
        cdp.call("Page.enable")
        cdp.call(
            "Emulation.setDeviceMetricsOverride",
            width=size[0], height=size[1], deviceScaleFactor=1, mobile=False,
        )  # fmt: skip
        data = f"rerun+http://127.0.0.1:{grpc}/proxy"
        if at_s is not None:  # a Viewer URL's #when= fragment sets the time cursor
            data += f"#when={TIMELINE}@{at_s:.0f}s"
        url = f"http://127.0.0.1:{web}/?url={urllib.parse.quote(data, safe='')}&renderer=webgl"
        cdp.call("Page.navigate", url=url)
        time.sleep(wait_s)
        gl = cdp.call(
            "Runtime.evaluate",
            expression="(() => { const c = document.createElement('canvas');"
            " const g = c.getContext('webgl2') || c.getContext('webgl');"
            " return g ? g.getParameter(g.RENDERER) : 'no webgl'; })()",
            returnByValue=True,
        )
        shot = cdp.call("Page.captureScreenshot", format="png")
        png = base64.b64decode(shot["data"])
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(png)
        return {"renderer": gl.get("result", {}).get("value"), "bytes": len(png)}
    finally:
        for proc in (browser, viewer):
            if proc is not None:  # the whole session it started, children included
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGTERM)
                proc.wait(timeout=20)
        shutil.rmtree(profile, ignore_errors=True)


def distinct_colours(png: Path) -> int:
    import matplotlib.image as mpimg

    img = (mpimg.imread(png)[..., :3] * 255).astype(np.uint8).reshape(-1, 3)
    return len(np.unique(img, axis=0))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plan_dir")
    parser.add_argument("--out", default="docs/pictures/rerun_web_demo.png")
    parser.add_argument("--wait", type=float, default=45.0, help="seconds to let it load")
    parser.add_argument(
        "--at", type=float, default=0.4, help="time cursor, as a fraction of the plan's time"
    )
    args = parser.parse_args()
    from orchard.export.rerun_view import export_rerun
    from orchard.export.timeline import read_timeline

    with tempfile.TemporaryDirectory() as tmp:
        rrd = export_rerun(args.plan_dir, Path(tmp) / "plan.rrd")
        at_s = args.at * read_timeline(args.plan_dir).makespan_s
        info = screenshot(rrd, Path(args.out), args.wait, (1600, 900), at_s)
    colours = distinct_colours(Path(args.out))
    print(f"wrote {args.out}: WebGL renderer {info['renderer']!r}, {colours} distinct colours")
    return 0 if colours > 50 else 1


if __name__ == "__main__":
    sys.exit(main())
