#!/usr/bin/env python3
"""The browser test of the web build (docs/WEB.md).

Serves dist/ (scripts/build_web.sh) with scripts/serve_web.sh on 127.0.0.1,
runs Debian's chromium headless with WebGL on SwiftShader, and drives it
through the DevTools protocol (a small client below, Python's standard
library only: chromium's one-shot --screenshot fires before a multi-frame
page is ready). For WebGL2 (GLSL 300 es) and WebGL1 (GLSL 100) it loads the
page at the render tests' fixed camera and light, waits for the frames,
screenshots the canvas, and checks that the head is drawn and matches the
desktop golden (tests/golden/default_paper.png, llvmpipe). It loads the Lee
Perry-Smith scan from ../shared/heads through ?head= (the OBJ, and the GLB
with its maps) and by dropping its files on the page, each against the
desktop's golden of the same head (tests/golden/lee_perry_smith.png), and a
head it cannot fetch. It also takes a 1280x720 screenshot with the HUD,
drives the touch controls, checks the wasm imports no GPU-timer function,
reads the frame statistics, and fails on any console error or warning
(WebGL's included) and any uncaught exception.

usage: web/test_web.py [--out DIR] [--chromium PATH] [--golden PNG]
"""

import argparse
import base64
import hashlib
import json
import math
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The render tests' view (tests/render.rs CAMERA, LIGHT, GOLDEN_SIZE).
CAMERA = "0.45,0.1,560"
LIGHT = "0.8,0.5,450"
GOLDEN_SIZE = (320, 180)
# Frames per scripted run: the summary leaves out the first 3
# (SUMMARY_SKIP_FRAMES), so 12 leave 9 to summarise.
FRAMES = 12
# The sample's background, src/gpu/stage.rs BACKGROUND (0.09, 0.09, 0.1).
BACKGROUND = (23, 23, 26)

# Agreement with the llvmpipe golden, in 8-bit steps. SwiftShader rounds
# texture filtering, pow and exp differently from llvmpipe. Measured on the
# 2-core Debian 12 VM (chromium 156, ANGLE on SwiftShader, against a golden
# that tests/render.rs's view gives on llvmpipe, Mesa 22.3.6): mean |diff|
# 0.132 LSB over all channels, 9 of 57 600 pixels (0.016%) over 24 LSB, all
# on the silhouette, where a pixel flips between head and background;
# WebGL1 and WebGL2 gave identical images. The Lee Perry-Smith scan (its
# 1024-texel maps, finer detail) measured 0.305 LSB and 0.019% pixels over
# 24 LSB, by ?head= (OBJ or GLB) and by a drop alike. The bounds keep a
# margin of 1.6x and 13x on the scan, about 4x and 15x on the built-in head.
MAX_MEAN_ABS_LSB = 0.5
OUTLIER_LSB = 24
MAX_OUTLIER_SHARE = 0.0025
# The head's share of the golden view (tests/render.rs, default head).
COVERAGE = (0.10, 0.45)

# The scan the loaded-head checks read, from ../shared/heads beside the
# clone (never copied: the test serves it through a link), and the desktop
# golden of the same view (tests/render.rs, "lee_perry_smith").
SCAN_DIR = os.path.join(os.path.dirname(ROOT), "shared", "heads", "lee_perry_smith")
SCAN_GOLDEN = os.path.join(ROOT, "tests", "golden", "lee_perry_smith.png")
# Where the served folder links it: the page names files by this path.
SCAN_URL = "heads/lee_perry_smith"
SCAN_MAPS = f"albedo={SCAN_URL}/Map-COL.png&normal={SCAN_URL}/Infinite-Level_02_Tangent_SmoothUV.png"
# The files a user drops for the scan: the OBJ, its MTL and the maps it names.
SCAN_DROP = [
    "LeePerrySmith.obj",
    "LeePerrySmith.mtl",
    "Map-COL.png",
    "Infinite-Level_02_Tangent_SmoothUV.png",
]
# The scan's share of the golden view, as the desktop renders it (21.6%).
SCAN_COVERAGE = (0.15, 0.30)

# gl.js functions behind GPU timer queries: miniquad 0.4.11's versions throw
# on WebGL2 and without EXT_disjoint_timer_query, so the wasm must not even
# import them (src/gpu/gl/timer.rs compiles them out).
TIMER_IMPORTS = {
    "glGenQueries",
    "glDeleteQueries",
    "glBeginQuery",
    "glEndQuery",
    "glGetQueryObjectiv",
    "glGetQueryObjectui64v",
    "sapp_is_elapsed_timer_supported",
}

PAGE_TIMEOUT_S = 180


class TestFailure(Exception):
    pass


# Checks that held, for the closing "N passed, N failed" line CI reads.
PASSED = [0]


def check(ok, msg):
    if not ok:
        raise TestFailure(msg)
    PASSED[0] += 1


# --- PNG, decoding only what chromium and the image crate write -----------


def read_png(data):
    """(width, height, rows of RGB tuples) of an 8-bit, non-interlaced PNG."""
    check(data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG")
    i, idat, ihdr = 8, b"", None
    while i < len(data):
        (n,) = struct.unpack(">I", data[i : i + 4])
        kind, body = data[i + 4 : i + 8], data[i + 8 : i + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        i += 12 + n
    w, h, depth, color, _, _, interlace = ihdr
    channels = {2: 3, 6: 4}.get(color)
    check(depth == 8 and channels and interlace == 0, f"unsupported PNG {ihdr}")
    raw = zlib.decompress(idat)
    stride = w * channels
    prev = bytearray(stride)
    pixels = []
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pred) & 255
        pixels.extend(tuple(line[x : x + 3]) for x in range(0, stride, channels))
        prev = line
    return w, h, pixels


def is_background(p):
    return all(abs(p[i] - BACKGROUND[i]) <= 1 for i in range(3))


def coverage(pixels):
    return sum(not is_background(p) for p in pixels) / len(pixels)


def black_holes(pixels):
    return sum(1 for p in pixels if not is_background(p) and max(p) < 6)


def compare(a, b):
    """Mean |difference| over all channels (LSB) and the share of pixels
    whose largest channel difference exceeds OUTLIER_LSB."""
    total, outliers = 0, 0
    for p, q in zip(a, b):
        d = [abs(p[i] - q[i]) for i in range(3)]
        total += sum(d)
        outliers += max(d) > OUTLIER_LSB
    return total / (3 * len(a)), outliers / len(a)


# --- A DevTools protocol client over a minimal WebSocket ------------------


class WebSocket:
    """RFC 6455 client: text frames out (masked), frames in, pings answered."""

    def __init__(self, url):
        rest = url.split("://", 1)[1]
        hostport, path = rest.split("/", 1)
        host, port = hostport.split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=PAGE_TIMEOUT_S)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                f"GET /{path} HTTP/1.1\r\nHost: {hostport}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                "Sec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            check(chunk, "DevTools closed the WebSocket handshake")
            head += chunk
        head, self.buf = head.split(b"\r\n\r\n", 1)
        check(b" 101 " in head.split(b"\r\n")[0], f"WebSocket refused: {head[:80]!r}")
        accept = base64.b64encode(
            hashlib.sha1((key + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11").encode()).digest()
        )
        check(accept in head, "bad Sec-WebSocket-Accept")

    def _read(self, n):
        while len(self.buf) < n:
            chunk = self.sock.recv(1 << 20)
            check(chunk, "DevTools closed the connection")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def _send(self, opcode, payload):
        n = len(payload)
        if n < 126:
            header = struct.pack(">BB", 0x80 | opcode, 0x80 | n)
        elif n < 1 << 16:
            header = struct.pack(">BBH", 0x80 | opcode, 0x80 | 126, n)
        else:
            header = struct.pack(">BBQ", 0x80 | opcode, 0x80 | 127, n)
        mask = os.urandom(4)
        masked = bytes(c ^ mask[i % 4] for i, c in enumerate(payload))
        self.sock.sendall(header + mask + masked)

    def send(self, text):
        self._send(0x1, text.encode())

    def recv(self):
        message = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                (n,) = struct.unpack(">H", self._read(2))
            elif n == 127:
                (n,) = struct.unpack(">Q", self._read(8))
            mask = self._read(4) if b1 & 0x80 else None
            payload = self._read(n)
            if mask:
                payload = bytes(c ^ mask[i % 4] for i, c in enumerate(payload))
            opcode = b0 & 0x0F
            if opcode == 0x9:
                self._send(0xA, payload)
                continue
            if opcode == 0x8:
                raise TestFailure("DevTools closed the connection")
            message += payload
            if b0 & 0x80:
                return message.decode()


class Browser:
    """One chromium, one page per `Page`; every console message and
    exception of every page lands in `problems`."""

    def __init__(self, ws_url):
        self.ws = WebSocket(ws_url)
        self.next_id = 0
        self.problems = []
        self.console = []

    def call(self, method, params=None, session=None):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self.ws.send(json.dumps(msg))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise TestFailure(f"{method}: {reply['error']}")
                return reply["result"]
            self._event(reply)

    def _event(self, e):
        method, p = e.get("method"), e.get("params", {})
        if method == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p["args"])
            self.console.append(f"console.{p['type']}: {text}")
            if p["type"] in ("error", "warning", "assert"):
                self.problems.append(f"console.{p['type']}: {text}")
        elif method == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            text = d.get("exception", {}).get("description", d.get("text"))
            self.problems.append(f"uncaught exception: {text}")
        elif method == "Log.entryAdded":
            entry = p["entry"]
            self.console.append(f"log.{entry['level']} ({entry['source']}): {entry['text']}")
            if entry["level"] in ("error", "warning"):
                self.problems.append(f"{entry['source']} {entry['level']}: {entry['text']}")


class Page:
    def __init__(self, browser, width, height, touch=False):
        self.b = browser
        target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = browser.call(
            "Target.attachToTarget", {"targetId": target, "flatten": True}
        )["sessionId"]
        for domain in ("Runtime", "Log", "Page"):
            self.call(f"{domain}.enable")
        self.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
        )
        if touch:
            self.call("Emulation.setTouchEmulationEnabled", {"enabled": True, "maxTouchPoints": 2})

    def call(self, method, params=None):
        return self.b.call(method, params, self.session)

    def eval(self, expr, await_promise=False):
        r = self.call(
            "Runtime.evaluate",
            {"expression": expr, "returnByValue": True, "awaitPromise": await_promise},
        )
        check("exceptionDetails" not in r, f"{expr}: {r.get('exceptionDetails')}")
        return r["result"].get("value")

    def stats(self):
        return self.eval("window.skinStats || null")

    def wait(self, done, what):
        deadline = time.monotonic() + PAGE_TIMEOUT_S
        while time.monotonic() < deadline:
            s = self.stats()
            check(not self.b.problems, f"{what}: {self.b.problems}")
            if s and done(s):
                return s
            time.sleep(0.2)
        raise TestFailure(f"{what}: not done after {PAGE_TIMEOUT_S} s; stats {self.stats()}")

    def wait_frames(self, n):
        first = self.stats()["frames"]
        return self.wait(lambda s: s["frames"] >= first + n, f"{n} more frames")

    def screenshot(self):
        r = self.call("Page.captureScreenshot", {"format": "png"})
        return base64.b64decode(r["data"])

    def touch(self, kind, points):
        self.call(
            "Input.dispatchTouchEvent",
            {"type": kind, "touchPoints": [{"x": x, "y": y, "id": i} for i, (x, y) in points]},
        )


# --- The checks ------------------------------------------------------------


def scripted(browser, base, out, name, query, size, golden, head_share=COVERAGE):
    w, h = size
    page = Page(browser, w, h)
    page.call("Page.navigate", {"url": f"{base}/?{query}"})
    s = page.wait(lambda s: s["summary"] is not None, f"{name}: the ?frames run")
    png = page.screenshot()
    path = os.path.join(out, f"{name}.png")
    with open(path, "wb") as f:
        f.write(png)
    sw, sh, pixels = read_png(png)
    check((sw, sh) == (w, h), f"{name}: screenshot is {sw}x{sh}, asked for {w}x{h}")
    summary = s["summary"]
    check(summary["frames"] == FRAMES, f"{name}: summary of {summary['frames']} frames")
    check(summary["gpu_ms"] is None, f"{name}: a GPU time on the web: {summary['gpu_ms']}")
    check(summary["interval_ms"]["count"] > 0, f"{name}: no frame intervals")
    result = {"name": name, "screenshot": path, "webgl": s["webgl"], "summary": summary,
              "progress": s.get("progress", []), "notes": s.get("notes", [])}
    if golden:
        gw, gh, gpix = golden
        check((gw, gh) == (w, h), f"{name}: golden is {gw}x{gh}")
        c = coverage(pixels)
        check(head_share[0] <= c <= head_share[1], f"{name}: the head covers {c:.1%}")
        holes = black_holes(pixels)
        check(holes == 0, f"{name}: {holes} black pixels inside the head")
        mean, share = compare(gpix, pixels)
        result.update(coverage=c, mean_abs_lsb=mean, outlier_share=share)
        print(
            f"{name}: WebGL{s['webgl']} GLSL {summary['glsl']}: mean |diff| {mean:.3f} LSB, "
            f"{share:.3%} pixels over {OUTLIER_LSB} LSB, coverage {c:.1%} ({path})"
        )
        check(
            mean <= MAX_MEAN_ABS_LSB and share <= MAX_OUTLIER_SHARE,
            f"{name}: differs from the golden: mean {mean:.3f} LSB (max {MAX_MEAN_ABS_LSB}), "
            f"{share:.3%} outliers (max {MAX_OUTLIER_SHARE:.2%}); see {path}",
        )
    return result, pixels


def compare_with(name, pixels, golden, path):
    """The scripted check's comparison, for a page not loaded by scripted()."""
    gw, gh, gpix = golden
    mean, share = compare(gpix, pixels)
    print(f"{name}: mean |diff| {mean:.3f} LSB, {share:.3%} pixels over {OUTLIER_LSB} LSB ({path})")
    check(
        mean <= MAX_MEAN_ABS_LSB and share <= MAX_OUTLIER_SHARE,
        f"{name}: differs from the golden: mean {mean:.3f} LSB (max {MAX_MEAN_ABS_LSB}), "
        f"{share:.3%} outliers (max {MAX_OUTLIER_SHARE:.2%}); see {path}",
    )
    return mean, share


def scan_by_query(browser, base, out, view, golden):
    """?head= with the OBJ (its MTL and maps fetched by the page), and with
    the GLB three.js ships plus the maps beside it: both as the desktop
    renders the OBJ."""
    results = []
    for name, query in [
        ("scan_obj", f"head={SCAN_URL}/LeePerrySmith.obj"),
        ("scan_glb", f"head={SCAN_URL}/original/LeePerrySmith.glb&{SCAN_MAPS}"),
    ]:
        q = f"{view}&{query}&no-hud=1&webgl=2"
        r, _ = scripted(browser, base, out, name, q, GOLDEN_SIZE, golden, SCAN_COVERAGE)
        results.append(r)
    return results


def scan_by_drop(browser, base, out, view, golden):
    """Dropping the scan's files on the page (a DataTransfer of the files,
    fetched from the server, dispatched as a drop on the canvas): the page
    starts again with them, as the desktop renders the OBJ."""
    w, h = GOLDEN_SIZE
    page = Page(browser, w, h)
    page.call("Page.navigate", {"url": f"{base}/?{view}&no-hud=1&webgl=2"})
    page.wait(lambda s: s["summary"] is not None, "drop: the page before the drop")
    names = json.dumps([f"{SCAN_URL}/{n}" for n in SCAN_DROP])
    page.eval(
        f"(async () => {{ const dt = new DataTransfer();"
        f" for (const url of {names}) {{"
        f"   const blob = await (await fetch(url)).blob();"
        f"   dt.items.add(new File([blob], url.split('/').pop())); }}"
        f" document.querySelector('#glcanvas').dispatchEvent("
        f"   new DragEvent('drop', {{dataTransfer: dt, bubbles: true, cancelable: true}})); }})()",
        await_promise=True,
    )
    deadline = time.monotonic() + PAGE_TIMEOUT_S
    s = None
    while time.monotonic() < deadline:
        check(not browser.problems, f"drop: {browser.problems}")
        try:
            s = page.eval("location.search.includes('dropped') && window.skinStats || null")
        except TestFailure:
            s = None  # the page is being replaced
        if s and s.get("summary"):
            break
        time.sleep(0.2)
    check(s and s.get("summary"), f"drop: no summary after {PAGE_TIMEOUT_S} s: {s}")
    check(
        any(k.startswith("dropped/") and k.endswith(".obj") for k in s["files"]),
        f"drop: the page holds {sorted(s['files'])}",
    )
    png = page.screenshot()
    path = os.path.join(out, "scan_drop.png")
    with open(path, "wb") as f:
        f.write(png)
    _, _, pixels = read_png(png)
    mean, share = compare_with("scan_drop", pixels, golden, path)
    return {"name": "scan_drop", "screenshot": path, "summary": s["summary"],
            "mean_abs_lsb": mean, "outlier_share": share}


def missing_head(browser, base):
    """A head the server does not have: one line on the page naming the
    file and the HTTP status. The browser's own 404 console line is expected."""
    page = Page(browser, 640, 200)
    page.call("Page.navigate", {"url": f"{base}/?head=heads/none.obj"})
    deadline = time.monotonic() + PAGE_TIMEOUT_S
    s = None
    while time.monotonic() < deadline:
        s = page.stats()
        if s and s["errors"]:
            break
        time.sleep(0.2)
    check(s and s["errors"], f"?head=heads/none.obj: not reported: {s}")
    line = s["errors"][0]
    check("heads/none.obj" in line and "HTTP 404" in line and "\n" not in line,
          f"?head=heads/none.obj: reported as {line!r}")
    shown = page.eval("document.getElementById('status').textContent")
    check("heads/none.obj" in shown, f"?head=heads/none.obj: the page shows {shown!r}")
    time.sleep(0.5)  # the trap after the message reaches the console too
    browser.problems.clear()
    print(f"?head=heads/none.obj: reported as {line!r}")


def serve_folder(dist, scan):
    """A temp folder serving dist/ and, when given, the scan under
    heads/lee_perry_smith, as links."""
    site = tempfile.mkdtemp(prefix="skin-web-site-")
    for name in os.listdir(dist):
        os.symlink(os.path.join(dist, name), os.path.join(site, name))
    if scan:
        os.makedirs(os.path.join(site, "heads"))
        os.symlink(scan, os.path.join(site, SCAN_URL))
    return site


def hud_panel(w, h):
    """The compact HUD panel's width and height in a w x h page: the
    formula of src/app/hud.rs panel_rect (24 columns and 2 lines of the 6x8
    font, a 16-pixel graph, 4-pixel margins; doubled from 1000x600 up)."""
    k = 2 if w >= 1000 and h >= 600 else 1
    return (24 * 6 + 2 * 4) * k, (2 * 8 + 16 + 3 * 4) * k


def head_under_hud(pixels, w, h, gap=4):
    """Head pixels (off the background by more than 2) inside the HUD's
    corner, grown by `gap` pixels."""
    pw, ph = hud_panel(w, h)
    return sum(
        1
        for y in range(min(ph + gap, h))
        for x in range(min(pw + gap, w))
        if any(abs(pixels[y * w + x][i] - BACKGROUND[i]) > 2 for i in range(3))
    )


def hud_and_head(pixels, w, h):
    """The head in the middle, the HUD's light text in the top-left corner."""
    middle = [pixels[y * w + x] for y in range(h // 4, 3 * h // 4) for x in range(w // 4, 3 * w // 4)]
    corner = [pixels[y * w + x] for y in range(0, h // 6) for x in range(0, w // 4)]
    return coverage(middle), sum(min(p) > 180 for p in corner)


def touch_controls(browser, base):
    """One finger orbits, two fingers pinch (zoom): miniquad's wasm touch
    events reach src/app/controls.rs. The camera is read from the frame stats."""
    w, h = 640, 360
    page = Page(browser, w, h, touch=True)
    page.call("Page.navigate", {"url": f"{base}/?camera={CAMERA}&light={LIGHT}"})
    page.wait(lambda s: s["frames"] >= 3, "touch: first frames")
    before = page.stats()["last"]
    page.touch("touchStart", [(1, (w / 2, h / 2))])
    for step in range(1, 6):
        page.touch("touchMove", [(1, (w / 2 + 20 * step, h / 2))])
    page.touch("touchEnd", [])
    orbited = page.wait_frames(2)["last"]
    # Yaw wraps at a full turn (src/scene/camera.rs).
    yaw_change = math.remainder(orbited["yaw"] - before["yaw"], 2 * math.pi)
    check(abs(yaw_change) > 0.3, f"touch: one-finger drag of 100 px turned yaw by {yaw_change:.3f} rad")
    check(abs(orbited["distance"] - before["distance"]) < 1e-3, "touch: one finger zoomed")
    a, b = (w / 2 - 50, h / 2), (w / 2 + 50, h / 2)
    page.touch("touchStart", [(1, a), (2, b)])
    for step in range(1, 6):
        page.touch("touchMove", [(1, (a[0] - 20 * step, a[1])), (2, (b[0] + 20 * step, b[1]))])
    page.touch("touchEnd", [])
    pinched = page.wait_frames(2)["last"]
    ratio = pinched["distance"] / orbited["distance"]
    check(ratio < 0.5, f"touch: pinching 100 -> 300 px changed the distance by x{ratio:.3f}")
    print(f"touch: drag turned yaw by {yaw_change:+.3f} rad, pinch-out scaled distance x{ratio:.3f}")
    return page


def bad_option(browser, base):
    """A mistake in the query is one line on the console and the page,
    as on the desktop's stderr; these errors are the expected ones."""
    page = Page(browser, 640, 200)
    page.call("Page.navigate", {"url": f"{base}/?model=pbr"})
    deadline = time.monotonic() + PAGE_TIMEOUT_S
    while time.monotonic() < deadline:
        s = page.stats()
        if s and s["errors"]:
            break
        time.sleep(0.2)
    check(s and s["errors"] and "--model" in s["errors"][0], f"?model=pbr: not reported: {s}")
    shown = page.eval("document.getElementById('status').textContent")
    check("--model" in shown, f"?model=pbr: the page shows {shown!r}")
    time.sleep(0.5)  # the trap after the message reaches the console too
    browser.problems.clear()
    print(f"?model=pbr: reported as {s['errors'][0]!r}")


def context_lost(page):
    """A lost WebGL context (WEBGL_lose_context) shows a clear message on
    the page instead of a blank canvas; the console warning it logs is the
    expected one."""
    lost = page.eval(
        "(() => { const c = document.querySelector('#glcanvas');"
        " const g = c.getContext('webgl2') || c.getContext('webgl');"
        " const x = g && g.getExtension('WEBGL_lose_context');"
        " if (!x) return false; x.loseContext(); return true; })()"
    )
    check(lost, "context lost: WEBGL_lose_context is missing")
    deadline = time.monotonic() + PAGE_TIMEOUT_S
    shown = ""
    while time.monotonic() < deadline:
        shown = page.eval("document.getElementById('status').textContent") or ""
        if "reload" in shown:
            break
        time.sleep(0.2)
    check("reload" in shown, f"context lost: the page shows {shown!r}")
    print(f"context lost: the page shows {shown!r}")


def wasm_imports(page):
    return page.eval(
        "fetch('skin-sample.wasm').then(r => r.arrayBuffer())"
        ".then(b => WebAssembly.Module.imports(new WebAssembly.Module(b)).map(i => i.name))",
        await_promise=True,
    )


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_http(url, proc, what):
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        check(proc.poll() is None, f"{what} exited with status {proc.returncode}")
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                return r.read()
        except OSError:
            time.sleep(0.2)
    raise TestFailure(f"{what}: {url} did not answer")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", help="where the screenshots go (default: a new temp folder)")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--golden", default=os.path.join(ROOT, "tests/golden/default_paper.png"))
    args = ap.parse_args()
    dist = os.path.join(ROOT, "dist")
    check(os.path.isfile(os.path.join(dist, "index.html")), "dist/ not built: bash scripts/build_web.sh")
    check(os.access(args.chromium, os.X_OK), f"{args.chromium}: no chromium (apt-get install chromium)")
    check(os.path.isfile(args.golden), f"{args.golden}: no golden image (tests/render.rs makes it)")
    with open(args.golden, "rb") as f:
        golden = read_png(f.read())
    out = args.out or tempfile.mkdtemp(prefix="skin-web-test-")
    os.makedirs(out, exist_ok=True)
    scan = SCAN_DIR if os.path.isdir(SCAN_DIR) else None
    check(scan or not os.environ.get("CI"), f"{SCAN_DIR} is missing; CI must have the shared heads")
    if not scan:
        print(f"note: {SCAN_DIR} not found: the loaded-head checks are skipped")
    site = serve_folder(dist, scan)
    profile = tempfile.mkdtemp(prefix="skin-web-chromium-")
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    server = browser_proc = None
    log = open(os.path.join(out, "chromium.log"), "wb")
    try:
        server = subprocess.Popen(
            ["bash", os.path.join(ROOT, "scripts/serve_web.sh"), str(port), site],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        wait_http(base + "/", server, "scripts/serve_web.sh")
        browser_proc = subprocess.Popen(
            [
                args.chromium,
                "--headless",
                "--no-sandbox",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-quic",
                f"--user-data-dir={profile}",
                "--use-gl=angle",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--remote-debugging-address=127.0.0.1",
                "--remote-debugging-port=0",
                "--hide-scrollbars",
                "--mute-audio",
                "about:blank",
            ],
            stdout=log,
            stderr=log,
        )
        port_file = os.path.join(profile, "DevToolsActivePort")
        deadline = time.monotonic() + 60
        while not (os.path.exists(port_file) and len(open(port_file).read().split()) >= 2):
            check(browser_proc.poll() is None, f"chromium exited: see {log.name}")
            check(time.monotonic() < deadline, "chromium did not open DevTools")
            time.sleep(0.2)
        devtools_port, path = open(port_file).read().split()[:2]
        browser = Browser(f"ws://127.0.0.1:{devtools_port}{path}")

        view = f"frames={FRAMES}&still=1&camera={CAMERA}&light={LIGHT}&model=paper"
        results = []
        for name, webgl, glsl in [("webgl2", 2, "300 es"), ("webgl1", 1, "100")]:
            q = f"{view}&no-hud=1&webgl={webgl}"
            r, _ = scripted(browser, base, out, name, q, GOLDEN_SIZE, golden)
            check(r["webgl"] == webgl, f"{name}: got a WebGL{r['webgl']} context")
            check(r["summary"]["glsl"] == glsl, f"{name}: GLSL {r['summary']['glsl']}, not {glsl}")
            results.append(r)

        # The techniques beyond the paper: screen-space scattering with HDR
        # on WebGL2 (float targets through EXT_color_buffer_float), and its
        # stated fallback on WebGL1, the pre-integrated lookup without HDR.
        # Each against the desktop's golden of what should run.
        for name, webgl, query, look, hdr in [
            ("webgl2_sss_hdr", 2, "model=sss&hdr=1", "sss", True),
            ("webgl1_sss_fallback", 1, "model=sss&hdr=1", "preintegrated", False),
            ("webgl1_preintegrated", 1, "model=preintegrated", "preintegrated", False),
        ]:
            # WebGL1 has no float targets, but a depth map: the fallback
            # keeps its shadows (technique.rs effective).
            golden_name = {"sss": "default_sss_hdr", "preintegrated": "default_preintegrated"}[look]
            with open(os.path.join(ROOT, f"tests/golden/{golden_name}.png"), "rb") as f:
                g = read_png(f.read())
            base_view = view.replace("&model=paper", "")
            q = f"{base_view}&{query}&no-hud=1&webgl={webgl}"
            r, _ = scripted(browser, base, out, name, q, GOLDEN_SIZE, g)
            s = r["summary"]
            check(s["look"] == look, f"{name}: runs {s['look']}, expected {look}")
            check(s["float_targets"] == (webgl == 2), f"{name}: float targets {s['float_targets']}")
            results.append(r)

        # The default view at each window size from the smallest up: no head
        # pixel where the compact HUD sits (drawn without it), and the page
        # with it, to look at.
        for w, h in [(640, 360), (1280, 720), (1920, 1080)]:
            q = f"frames={FRAMES}&still=1&no-hud=1"
            r, pixels = scripted(browser, base, out, f"default_{w}x{h}_no_hud", q, (w, h), None)
            under = head_under_hud(pixels, w, h)
            check(under == 0, f"default view {w}x{h}: {under} head pixels under the HUD's corner")
            scripted(browser, base, out, f"default_{w}x{h}", f"frames={FRAMES}&still=1", (w, h), None)
            print(f"default view {w}x{h}: the HUD's corner {hud_panel(w, h)} px is clear of the head")

        # The page as a user sees it: 1280x720, the HUD on, the browser's
        # choice of WebGL version.
        r, pixels = scripted(browser, base, out, "page_1280x720", view, (1280, 720), None)
        head, hud = hud_and_head(pixels, 1280, 720)
        check(head > 0.2, f"page_1280x720: the head covers {head:.1%} of the middle")
        check(hud > 20, f"page_1280x720: no HUD text in the top-left corner ({hud} light pixels)")
        print(f"page_1280x720: WebGL{r['webgl']}, head {head:.1%} of the middle, {r['screenshot']}")
        results.append(r)

        # Heads in the browser: the scan by ?head= (OBJ, GLB) and by a drop.
        if scan:
            with open(SCAN_GOLDEN, "rb") as f:
                scan_golden = read_png(f.read())
            results += scan_by_query(browser, base, out, view, scan_golden)
            results.append(scan_by_drop(browser, base, out, view, scan_golden))
            progress = results[-3]["progress"]
            check(any("Loading heads/lee_perry_smith/LeePerrySmith.obj" in p for p in progress),
                  f"?head=: no progress shown: {progress}")

        page = touch_controls(browser, base)
        imports = set(wasm_imports(page))
        bad = sorted(imports & TIMER_IMPORTS)
        check(not bad, f"the wasm imports GPU-timer functions of gl.js: {bad}")

        check(not browser.problems, f"console: {browser.problems}")
        context_lost(page)
        browser.problems.clear()
        bad_option(browser, base)
        missing_head(browser, base)
        for r in results:
            s = r["summary"]
            print(
                f"{r['name']}: {s['renderer']} / {s['gl_version']}, frame interval p50 "
                f"{s['interval_ms']['p50']:.1f} ms, cpu p50 {s['cpu_ms']['p50']:.1f} ms, "
                f"gpu n/a, start-up {s['startup_ms']:.0f} ms"
            )
        with open(os.path.join(out, "results.json"), "w") as f:
            json.dump({"results": results, "console": browser.console}, f, indent=1)
        print(f"web test passed; screenshots and results.json in {out}")
    finally:
        for p in (browser_proc, server):
            if p and p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
        log.close()
        shutil.rmtree(profile, ignore_errors=True)
        shutil.rmtree(site, ignore_errors=True)


if __name__ == "__main__":
    try:
        main()
    except TestFailure as e:
        print(f"web test FAILED: {e}", file=sys.stderr)
        print(f"web: {PASSED[0]} passed, 1 failed")
        sys.exit(1)
    print(f"web: {PASSED[0]} passed, 0 failed")
