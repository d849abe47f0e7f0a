#!/usr/bin/env python3
"""Opens a `cellplan view` page in headless Chromium (DevTools protocol over --remote-debugging-pipe)
and reports what a test needs as JSON on stdout: console errors and exceptions, how long the page took
to open, the segment list, and screenshots of the 3D canvas at t = 0 and t = T/2 (how much of the
canvas is drawn, how many pixels changed between the two).

  render_viewer.py --html plan.html [--screenshot page.png --at 0.4] [--out-dir DIR] [--repeat N]

Standard library only (the PNGs are decoded here with zlib)."""
import argparse
import base64
import fcntl
import json
import os
import select
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

CLEAR_RGB = (0xE9, 0xEC, 0xEF)  # the viewer's clear colour


class Browser:
    def __init__(self, chromium, width, height):
        self.profile = tempfile.mkdtemp(prefix="cellplan-chromium-")
        to_browser_r, self.to_browser_w = os.pipe()
        self.from_browser_r, from_browser_w = os.pipe()
        args = [
            chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--disable-extensions", "--disable-default-apps", "--mute-audio", "--hide-scrollbars",
            # WebGL without a GPU: SwiftShader, Chromium's software renderer.
            "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--user-data-dir=" + self.profile, "--remote-debugging-pipe",
            "--window-size=%d,%d" % (width, height), "about:blank",
        ]
        # Chromium reads commands on fd 3 and writes answers on fd 4: move the pipe ends above any
        # fd the child might be given, then onto 3 and 4 in the child (dup2 clears close-on-exec).
        hi_r = fcntl.fcntl(to_browser_r, fcntl.F_DUPFD, 100)
        hi_w = fcntl.fcntl(from_browser_w, fcntl.F_DUPFD, 100)

        def child_fds():
            os.dup2(hi_r, 3)
            os.dup2(hi_w, 4)
            os.close(hi_r)
            os.close(hi_w)
        self.log = open(os.path.join(self.profile, "stderr.log"), "w+b")  # never a pipe: it could fill
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=self.log, preexec_fn=child_fds, close_fds=False)
        os.close(hi_r)
        os.close(hi_w)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.buf = b""
        self.next_id = 0
        self.events = []
        self.session = None

    def _read_message(self, timeout):
        deadline = time.time() + timeout
        while b"\0" not in self.buf:
            left = deadline - time.time()
            if left <= 0:
                raise TimeoutError("no answer from chromium")
            r, _, _ = select.select([self.from_browser_r], [], [], left)
            if r:
                chunk = os.read(self.from_browser_r, 1 << 20)
                if not chunk:
                    self.log.seek(0)
                    raise RuntimeError("chromium closed the pipe: " + self.log.read().decode(errors="replace")[-2000:])
                self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=True, timeout=60):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self.to_browser_w, json.dumps(msg).encode() + b"\0")
        while True:
            m = self._read_message(timeout)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError("%s: %s" % (method, m["error"]))
                return m.get("result", {})
            self.events.append(m)

    def pump(self, seconds):
        end = time.time() + seconds
        while time.time() < end:
            try:
                self.events.append(self._read_message(max(0.01, end - time.time())))
            except TimeoutError:
                break

    def evaluate(self, expr):
        r = self.send("Runtime.evaluate", {"expression": expr, "returnByValue": True, "awaitPromise": True})
        if "exceptionDetails" in r:
            raise RuntimeError("evaluate %s: %s" % (expr, r["exceptionDetails"]))
        return r["result"].get("value")

    def close(self):
        try:
            self.send("Browser.close", session=False, timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


def decode_png(data):
    """RGB(A) 8-bit PNG -> (width, height, channels, bytes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat = 8, b""
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            w, h, depth, color = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and color in (2, 6), "unsupported PNG (depth %d, colour type %d)" % (depth, color)
            ch = 4 if color == 6 else 3
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = w * ch
    out = bytearray(h * stride)
    prev = bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(ch, stride):
                line[i] = (line[i] + line[i - ch]) & 255
        elif f == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif f == 3:
            for i in range(stride):
                left = line[i - ch] if i >= ch else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - ch] if i >= ch else 0
                b = prev[i]
                c = prev[i - ch] if i >= ch else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        out[y * stride:(y + 1) * stride] = line
        prev = line
    return w, h, ch, bytes(out)


def drawn_fraction(img):
    w, h, ch, px = img
    drawn = 0
    for i in range(0, w * h * ch, ch):
        if abs(px[i] - CLEAR_RGB[0]) + abs(px[i + 1] - CLEAR_RGB[1]) + abs(px[i + 2] - CLEAR_RGB[2]) > 24:
            drawn += 1
    return drawn / float(w * h)


def changed_pixels(a, b):
    assert a[:3] == b[:3], "screenshots differ in size"
    w, h, ch, pa = a
    pb = b[3]
    n = 0
    for i in range(0, w * h * ch, ch):
        if abs(pa[i] - pb[i]) + abs(pa[i + 1] - pb[i + 1]) + abs(pa[i + 2] - pb[i + 2]) > 30:
            n += 1
    return n


def screenshot(browser, clip=None):
    params = {"format": "png", "captureBeyondViewport": False}
    if clip:
        params["clip"] = dict(clip, scale=1)
    return base64.b64decode(browser.send("Page.captureScreenshot", params)["data"])


def cpu_seconds(root_pid):
    """User + system CPU time of a process and all its descendants (Linux /proc)."""
    total, todo, seen = 0.0, [root_pid], set()
    tick = os.sysconf("SC_CLK_TCK")
    while todo:
        pid = todo.pop()
        if pid in seen:
            continue
        seen.add(pid)
        try:
            stat = open("/proc/%d/stat" % pid).read()
            fields = stat[stat.rindex(")") + 2:].split()
            total += (int(fields[11]) + int(fields[12])) / tick
            for task in os.listdir("/proc/%d/task" % pid):
                todo += [int(c) for c in open("/proc/%d/task/%s/children" % (pid, task)).read().split()]
        except (OSError, ValueError):
            pass
    return total


def open_page(browser, url, timeout):
    cpu0 = cpu_seconds(browser.proc.pid)
    t0 = time.time()
    browser.send("Page.navigate", {"url": url})
    while time.time() - t0 < timeout:
        if browser.evaluate("!!(window.cellplanViewer && window.cellplanViewer.ready) || (window.cellplanViewerErrors || []).length > 0"):
            break
        time.sleep(0.02)
    wall_ms = (time.time() - t0) * 1000
    ready = bool(browser.evaluate("!!(window.cellplanViewer && window.cellplanViewer.ready)"))
    load_ms = browser.evaluate("window.cellplanViewer ? window.cellplanViewer.loadMs : null")
    phases = browser.evaluate(
        "(() => { const n = performance.getEntriesByType('navigation')[0] || {};"
        " const p = window.cellplanViewer ? window.cellplanViewer.phases : {};"
        " const out = {response_end: n.responseEnd, dom_interactive: n.domInteractive};"
        " for (const k in p) out[k] = p[k]; for (const k in out) out[k] = Math.round(out[k] || 0); return out; })()")
    phases["chromium_cpu_ms"] = round((cpu_seconds(browser.proc.pid) - cpu0) * 1000)
    return ready, wall_ms, load_ms, phases


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--html", required=True)
    ap.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    ap.add_argument("--width", type=int, default=1500)
    ap.add_argument("--height", type=int, default=950)
    ap.add_argument("--out-dir", help="write canvas_t0.png, canvas_half.png, page.png here")
    ap.add_argument("--screenshot", help="a full-page screenshot here, at --at of the plan")
    ap.add_argument("--at", type=float, default=0.4, help="fraction of the plan for --screenshot")
    ap.add_argument("--repeat", type=int, default=1, help="open the page N times (load-time benchmark)")
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--hover", action="append", default=[],
                    help="an obstacle name or workpiece id to hover over; its tooltip is reported")
    args = ap.parse_args()

    url = "file://" + os.path.abspath(args.html)
    browser = Browser(args.chromium, args.width, args.height)
    report = {"html": os.path.abspath(args.html), "html_bytes": os.path.getsize(args.html)}
    try:
        targets = browser.send("Target.getTargets", session=False)["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        browser.session = browser.send("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True},
                                       session=False)["sessionId"]
        browser.send("Page.enable")
        browser.send("Runtime.enable")
        browser.send("Log.enable")
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": args.width, "height": args.height, "deviceScaleFactor": 1, "mobile": False})
        opens = []
        for _ in range(max(1, args.repeat)):
            ready, wall_ms, load_ms, phases = open_page(browser, url, args.timeout)
            opens.append({"ready": ready, "wall_ms": round(wall_ms, 1), "load_ms": load_ms, "phases_ms": phases})
        report["opens"] = opens
        report["ready"] = all(o["ready"] for o in opens)
        if report["ready"]:
            report["webgl"] = browser.evaluate(
                "(() => { const c = document.createElement('canvas'); const g = c.getContext('webgl');"
                " if (!g) return null; const e = g.getExtension('WEBGL_debug_renderer_info');"
                " return e ? g.getParameter(e.UNMASKED_RENDERER_WEBGL) : g.getParameter(g.RENDERER); })()")
            v = "window.cellplanViewer"
            T = browser.evaluate(v + ".duration")
            report["duration_s"] = T
            report["segment_count"] = browser.evaluate(v + ".segmentCount")
            report["segment_rows"] = browser.evaluate("document.querySelectorAll('#segments tbody tr').length")
            report["workpiece_rows"] = browser.evaluate("document.querySelectorAll('#workpieces tbody tr').length")
            report["unreachable_rows"] = browser.evaluate("document.querySelectorAll('#workpieces td.bad').length")
            # Only the robot (and what it carries) moves: the trace and the targets are hidden.
            browser.evaluate(v + ".setOption('show-trace', false)")
            browser.evaluate(v + ".setOption('show-targets', false)")
            clip = browser.evaluate(v + ".canvasRect()")
            browser.evaluate(v + ".seek(0)")
            browser.pump(0.2)
            a_png = screenshot(browser, clip)
            browser.evaluate(v + ".seek(%r)" % (T / 2))
            browser.pump(0.2)
            report["state_half"] = browser.evaluate(v + ".state()")
            b_png = screenshot(browser, clip)
            a, b = decode_png(a_png), decode_png(b_png)
            report["canvas_size"] = [a[0], a[1]]
            report["drawn_fraction_t0"] = round(drawn_fraction(a), 4)
            report["drawn_fraction_half"] = round(drawn_fraction(b), 4)
            report["changed_pixels"] = changed_pixels(a, b)
            # Clicking a segment row jumps there and highlights it.
            if report["segment_count"] > 0:
                k = report["segment_count"] // 3
                browser.evaluate("document.querySelectorAll('#segments tbody tr')[%d].click()" % k)
                report["state_after_click"] = browser.evaluate(v + ".state()")
                report["clicked_row"] = k
            # Hover texts: obstacle names, why a workpiece is unreachable.
            hovers = {}
            for name in args.hover:
                pt = browser.evaluate(v + ".projectObject(%s)" % json.dumps(name))
                if pt:
                    browser.send("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": pt["x"], "y": pt["y"]})
                    browser.pump(0.1)
                hovers[name] = browser.evaluate(v + ".tooltip()") if pt else None
            browser.send("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": 0, "y": 0})
            report["hover"] = hovers
            # The link meshes instead of the collision model, where the cell has them.
            report["visual_enabled"] = not browser.evaluate("document.getElementById('geom-visual').disabled")
            if report["visual_enabled"]:
                browser.evaluate(v + ".seek(%r)" % (T / 2))
                browser.evaluate(v + ".setOption('geom-visual', true)")
                browser.evaluate(v + ".seek(%r)" % (T / 2))
                browser.pump(0.2)
                c_png = screenshot(browser, clip)
                report["visual_changed_pixels"] = changed_pixels(b, decode_png(c_png))
                browser.evaluate(v + ".setOption('geom-collision', true)")
                if args.out_dir:
                    os.makedirs(args.out_dir, exist_ok=True)
                    open(os.path.join(args.out_dir, "canvas_half_meshes.png"), "wb").write(c_png)
            if args.out_dir:
                os.makedirs(args.out_dir, exist_ok=True)
                open(os.path.join(args.out_dir, "canvas_t0.png"), "wb").write(a_png)
                open(os.path.join(args.out_dir, "canvas_half.png"), "wb").write(b_png)
            if args.screenshot or args.out_dir:
                browser.evaluate(v + ".setOption('show-trace', true)")
                browser.evaluate(v + ".setOption('show-targets', true)")
                browser.evaluate(v + ".seek(%r)" % (T * args.at))
                browser.pump(0.3)
                full = screenshot(browser)
                for path in [args.screenshot, args.out_dir and os.path.join(args.out_dir, "page.png")]:
                    if path:
                        open(path, "wb").write(full)
        browser.pump(0.2)
        errors = []
        for m in browser.events:
            method, p = m.get("method"), m.get("params", {})
            if method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                errors.append("console.%s: %s" % (p["type"], " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))))
            elif method == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                errors.append("exception: %s" % (d.get("exception", {}).get("description") or d.get("text")))
            elif method == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                errors.append("log: %s" % p["entry"].get("text"))
        report["errors"] = errors
        if report["ready"]:
            report["page_errors"] = browser.evaluate("window.cellplanViewerErrors")
    finally:
        browser.close()
    json.dump(report, sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
