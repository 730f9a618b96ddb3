#!/usr/bin/env python3
"""The HTML reports in a real headless browser (ctest `report_browser`).

Makes a run, a comparison of two runs and a small campaign with the tvsim binary, opens
each report page in Debian's chromium through the DevTools protocol (over
--remote-debugging-pipe: no network port), and checks that the page loads with no failed
request, no console error and no script exception, that every image decodes, and that a
screenshot of it is not blank. A broken page (a missing image, a console error, an
exception) must be caught too, so the checks themselves can fail.

Then the same run and campaign with their summary, manifest and results hand-edited the
way an attacker would (markup and script in every string and number field, paths to
/etc/passwd, a plot that is a link out of the run): the reports of those must load with
no script run (the title is not changed, no injected element or event attribute exists,
no script, iframe or object element, no console error: a blocked inline script would log
one) and must not embed /etc/passwd. A page that does run injected markup is caught by the
same check (the control).

Usage: report_browser_test.py TVSIM_BINARY SOURCE_DIR WORK_DIR
Screenshots are left in WORK_DIR/*.png.
"""
import base64
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

BROWSER_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--remote-debugging-pipe", "--hide-scrollbars", "--mute-audio"]


class Browser:
    """chromium driven over the DevTools pipe: fd 3 carries commands, fd 4 the replies."""

    def __init__(self, exe, profile):
        cmd_r, self.cmd_w = os.pipe()
        self.out_r, out_w = os.pipe()

        def child_fds():
            os.dup2(cmd_r, 3)
            os.dup2(out_w, 4)

        self.proc = subprocess.Popen([exe] + BROWSER_FLAGS + ["--user-data-dir=" + profile, "about:blank"],
                                     # 3 and 4 are kept open: the child's copies are made in child_fds
                                     pass_fds=sorted({3, 4, cmd_r, out_w}), preexec_fn=child_fds,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(cmd_r)
        os.close(out_w)
        self.buf = b""
        self.next_id = 0
        self.events = []

    def _read(self, deadline):
        while b"\0" not in self.buf:
            if time.time() > deadline:
                raise TimeoutError("no reply from the browser")
            chunk = os.read(self.out_r, 1 << 16)
            if not chunk:
                raise RuntimeError("the browser closed its pipe")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, params=None, session=None, timeout=30):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.cmd_w, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            m = self._read(deadline)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method, session, timeout=30):
        deadline = time.time() + timeout
        for i, e in enumerate(self.events):
            if e.get("method") == method and e.get("sessionId") == session:
                return self.events.pop(i)
        while True:
            m = self._read(deadline)
            if m.get("method") == method and m.get("sessionId") == session:
                return m
            self.events.append(m)

    def close(self):
        try:
            self.call("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def problems_of(events, session):
    """What went wrong while the page loaded: failed requests, console errors, exceptions."""
    out = []
    for e in events:
        if e.get("sessionId") != session:
            continue
        m, p = e.get("method"), e.get("params", {})
        if m == "Network.loadingFailed":
            out.append("request failed: " + p.get("errorText", ""))
        elif m == "Network.responseReceived" and p.get("response", {}).get("status", 200) >= 400:
            out.append("HTTP %s: %s" % (p["response"]["status"], p["response"].get("url", "")[:80]))
        elif m == "Runtime.exceptionThrown":
            out.append("exception: " + p.get("exceptionDetails", {}).get("text", ""))
        elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            out.append("console.%s" % p.get("type"))
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            out.append("log: " + p["entry"].get("text", "")[:120])
    return out


def decode_png(data):
    """RGB(A) 8-bit PNG -> (width, height, channels, rows of bytes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), "unexpected PNG format"
            ch = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * ch
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - ch] if i >= ch else 0
            b = prev[i]
            c = prev[i - ch] if i >= ch else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, ch, rows


def not_blank(png):
    """Share of pixels unlike the most common colour, and the number of distinct colours."""
    w, h, ch, rows = decode_png(png)
    counts = {}
    for r in rows:
        for x in range(0, w * ch, ch):
            k = r[x:x + 3]
            counts[k] = counts.get(k, 0) + 1
    common = max(counts.values())
    return 1.0 - common / float(w * h), len(counts)


def check_page(b, url, shot, failures, width=1280):
    t = b.call("Target.createTarget", {"url": "about:blank"})
    s = b.call("Target.attachToTarget", {"targetId": t["targetId"], "flatten": True})["sessionId"]
    for domain in ("Page", "Runtime", "Log", "Network"):
        b.call(domain + ".enable", session=s)
    b.call("Emulation.setDeviceMetricsOverride",
           {"width": width, "height": 900, "deviceScaleFactor": 1, "mobile": False}, session=s)
    b.call("Page.navigate", {"url": url}, session=s)
    b.wait_event("Page.loadEventFired", s)
    state = b.call("Runtime.evaluate", {"returnByValue": True, "expression": """(() => {
        const imgs = [...document.images];
        return {images: imgs.length,
                broken: imgs.filter(i => !(i.complete && i.naturalWidth > 0)).length,
                external: [...document.querySelectorAll('[src],[href]')]
                    .map(e => e.getAttribute('src') || e.getAttribute('href'))
                    .filter(u => !u.startsWith('data:') && !u.startsWith('#')).length,
                height: document.documentElement.scrollHeight,
                // Text that runs out of its card (a scene hash in a narrow column of a
                // comparison): elements ending right of the section that holds them.
                overflow: [...document.querySelectorAll('section code, section td, section th')]
                    .filter(e => { const s = e.closest('section');
                                   return e.getBoundingClientRect().right > s.getBoundingClientRect().right + 1; })
                    .map(e => e.textContent.slice(0, 40)),
                title: document.title};
    })()"""}, session=s)["result"]["value"]
    state["ran"] = b.call("Runtime.evaluate", {"returnByValue": True, "expression": SCRIPT_RAN},
                          session=s)["result"]["value"]
    height = min(int(state["height"]), 6000)
    full = b.call("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True,
                                             "clip": {"x": 0, "y": 0, "width": width, "height": height, "scale": 1}},
                  session=s)
    with open(shot, "wb") as f:
        f.write(base64.b64decode(full["data"]))
    small = b.call("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True,
                                              "clip": {"x": 0, "y": 0, "width": width, "height": min(height, 2400),
                                                       "scale": 0.25}}, session=s)
    share, colours = not_blank(base64.b64decode(small["data"]))
    problems = problems_of(b.events, s)
    b.call("Target.closeTarget", {"targetId": t["targetId"]})
    print(f"{url}: '{state['title']}', {state['images']} images ({state['broken']} broken, "
          f"{state['external']} external), {height} px, {share:.0%} non-background, {colours} colours, "
          f"problems {problems}, screenshot {shot}")
    return state, share, colours, problems


PAYLOAD_SCRIPT = "<script>document.title='PWNED';window.__pwned=1</script>"
PAYLOAD_IMG = "<img src=x onerror=\"document.title='PWNED';window.__pwned=1\">"
PAYLOAD_ATTR = "x\" onmouseover=\"window.__pwned=1\" data-x=\""
PAYLOAD_TAG = "</td></tr></table><b id=pwn>injected</b>"


def tamper_run(src, dst):
    """A copy of run directory src with every string and number field of its summary and
    manifest replaced by markup and script, and paths that lead out of it."""
    shutil.rmtree(dst, ignore_errors=True)
    shutil.copytree(src, dst, symlinks=True)
    with open(os.path.join(dst, "summary.json")) as f:
        s = json.load(f)
    for k in ("simulated_time", "steps", "wall_time", "steps_per_second", "realtime_factor", "duration"):
        s[k] = PAYLOAD_IMG
    s["status"] = PAYLOAD_ATTR
    s["reason"] = PAYLOAD_SCRIPT
    s["log"] = {"files": [PAYLOAD_TAG], "rows": PAYLOAD_SCRIPT, "rate": PAYLOAD_IMG, "columns": PAYLOAD_TAG}
    s["metrics"] = {PAYLOAD_SCRIPT: {"value": PAYLOAD_IMG, "unit": PAYLOAD_TAG},
                    "ctl.e1_rms": {"value": None, "unit": PAYLOAD_ATTR, "reason": PAYLOAD_SCRIPT}}
    s["events"] = [PAYLOAD_SCRIPT, PAYLOAD_TAG, 3]
    cams = s.get("frames", {}).get("cameras", {})
    for cam in list(cams):
        cams[cam]["video"] = "/etc/passwd"
        cams[cam]["fps"] = PAYLOAD_IMG
        cams[cam]["dir"] = "/etc"
    cams[PAYLOAD_ATTR] = {"dir": "../../..", "video": "../../../../etc/passwd"}
    s.setdefault("frames", {})["cameras"] = cams
    s["frames"]["warnings"] = [PAYLOAD_IMG]
    with open(os.path.join(dst, "summary.json"), "w") as f:
        json.dump(s, f)
    with open(os.path.join(dst, "manifest.json")) as f:
        m = json.load(f)
    m["title"] = "</title>" + PAYLOAD_SCRIPT
    m["scene"] = PAYLOAD_TAG
    m["scene_hash"] = PAYLOAD_ATTR
    m["seed"] = PAYLOAD_IMG
    m["dt"] = PAYLOAD_SCRIPT
    m["stepper"] = PAYLOAD_TAG
    m["command_line"] = [PAYLOAD_SCRIPT, PAYLOAD_ATTR]
    m["versions"] = {PAYLOAD_TAG: PAYLOAD_IMG}
    m["parameters"] = {PAYLOAD_SCRIPT: {"value": PAYLOAD_IMG, "overridden": PAYLOAD_TAG}}
    m["scene_copy"] = [{"file": PAYLOAD_SCRIPT, "copy": "../../../../../../../etc/passwd", "sha256": PAYLOAD_ATTR},
                       {"file": "/etc/passwd", "copy": "/etc/passwd", "sha256": ""}]
    m.setdefault("outputs", {}).setdefault("files", []).extend(["plots/evil.png", "/etc/passwd", "../../../../etc/passwd"])
    for p in m.get("plots", []):
        p["title"] = PAYLOAD_SCRIPT
    with open(os.path.join(dst, "manifest.json"), "w") as f:
        json.dump(m, f)
    os.symlink("/etc/passwd", os.path.join(dst, "plots", "evil.png"))


def tamper_campaign(src, dst):
    """A copy of campaign directory src whose cases' result.json files hold markup and
    script in every field (the table is gathered again from them by --collect)."""
    shutil.rmtree(dst, ignore_errors=True)
    shutil.copytree(src, dst, symlinks=True)
    cases = os.path.join(dst, "cases")
    for i, name in enumerate(sorted(os.listdir(cases))):
        path = os.path.join(cases, name, "result.json")
        with open(path) as f:
            r = json.load(f)
        r["reason"] = PAYLOAD_TAG + PAYLOAD_SCRIPT
        r["steps"] = PAYLOAD_IMG
        r["simulated_time"] = PAYLOAD_SCRIPT
        r["host"] = PAYLOAD_ATTR
        r["metrics"] = {k: {"value": PAYLOAD_IMG, "unit": PAYLOAD_SCRIPT} for k in r["metrics"]}
        r["metrics"][PAYLOAD_SCRIPT] = {"value": 1.0, "unit": PAYLOAD_TAG}
        if i == 0:
            r["params"] = {k: PAYLOAD_SCRIPT for k in r["params"]}  # not this case's: pending
        if i == 1:
            r["status"] = PAYLOAD_ATTR
        with open(path, "w") as f:
            json.dump(r, f)


SCRIPT_RAN = """(() => ({
    pwned: document.title === 'PWNED' || window.__pwned === 1,
    injected: document.getElementById('pwn') !== null,
    scripts: document.querySelectorAll('script,iframe,object,embed,frame').length,
    handlers: [...document.querySelectorAll('*')].filter(e => [...e.attributes].some(a => a.name.startsWith('on'))).length
}))()"""


def check_hostile_page(b, page, shot, failures):
    state, share, colours, problems = check_page(b, "file://" + os.path.abspath(page), shot, failures)
    ran = state.get("ran", {})
    if problems:
        failures.append(f"{page}: {problems}")
    if ran.get("pwned") or ran.get("injected") or ran.get("scripts") or ran.get("handlers"):
        failures.append(f"{page}: injected markup became part of the page: {ran}")
    with open(page, encoding="utf-8", errors="replace") as f:
        text = f.read()
    with open("/etc/passwd", "rb") as f:
        first = f.readline().strip()
    if first and (first.decode(errors="replace") in text or base64.b64encode(first)[:16].decode() in text):
        failures.append(f"{page}: holds /etc/passwd")
    return ran


def main():
    tvsim, source, work = sys.argv[1:4]
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        print("chromium is not installed (scripts/setup-debian.sh installs it)")
        return 1
    os.makedirs(work, exist_ok=True)
    run, campaign = os.path.join(work, "run"), os.path.join(work, "campaign")
    for d in (run, campaign):
        shutil.rmtree(d, ignore_errors=True)
    q = dict(check=True, stdout=subprocess.DEVNULL)
    subprocess.run([tvsim, "run", os.path.join(source, "tests/fixtures/scenes/outputs.xml"), "--quiet", "--out", run], **q)
    t0 = time.time()
    subprocess.run([tvsim, "report", run], **q)
    t_report = time.time() - t0
    both = os.path.join(work, "both.html")
    subprocess.run([tvsim, "report", run, run, "--out", both], **q)
    subprocess.run([tvsim, "sweep", os.path.join(source, "tests/fixtures/sweeps/gains.xml"), "--out", campaign,
                    "--jobs", "2", "--quiet"], **q)
    hostile_run, hostile_campaign = os.path.join(work, "hostile_run"), os.path.join(work, "hostile_campaign")
    tamper_run(run, hostile_run)
    tamper_campaign(campaign, hostile_campaign)
    hostile_pages = [os.path.join(work, "hostile_run.html"), os.path.join(work, "hostile_both.html"),
                     os.path.join(hostile_campaign, "report.html")]
    hostile_failures = []
    for args, page in (([hostile_run], hostile_pages[0]), ([hostile_run, run], hostile_pages[1])):
        rc = subprocess.run([tvsim, "report"] + args + ["--out", page], stdout=subprocess.DEVNULL).returncode
        if rc != 0:
            hostile_failures.append(f"tvsim report of the tampered run exited {rc}")
    subprocess.run([tvsim, "sweep", os.path.join(source, "tests/fixtures/sweeps/gains.xml"), "--out", hostile_campaign,
                    "--collect", "--quiet"], stdout=subprocess.DEVNULL)  # exit 1: cases are pending now
    control = os.path.join(work, "control.html")
    with open(control, "w") as f:
        f.write("<!doctype html><html><head><title>control</title></head><body><table><tr><td>" + PAYLOAD_TAG +
                PAYLOAD_IMG + "</td></tr></table></body></html>")
    bad = os.path.join(work, "broken.html")
    with open(bad, "w") as f:
        f.write("<!doctype html><html><body><h1>broken</h1><img src='missing.png'>"
                "<script>console.error('deliberate'); undefined_function();</script></body></html>")
    print(f"report of one run written in {t_report:.2f} s")

    failures = list(hostile_failures)
    profile = tempfile.mkdtemp(prefix="tvsim-chromium-")
    b = Browser(exe, profile)
    try:
        pages = [(os.path.join(run, "report.html"), "run_report.png", 10),
                 (both, "comparison_report.png", 18),
                 (os.path.join(campaign, "report.html"), "sweep_report.png", 4)]
        for page, shot, min_images in pages:
            state, share, colours, problems = check_page(b, "file://" + os.path.abspath(page),
                                                         os.path.join(work, shot), failures)
            if problems:
                failures.append(f"{page}: {problems}")
            if state["broken"] or state["external"]:
                failures.append(f"{page}: {state['broken']} broken and {state['external']} external resources")
            if state.get("overflow"):
                failures.append(f"{page}: text runs out of its card: {state['overflow'][:3]}")
            if state["images"] < min_images:
                failures.append(f"{page}: {state['images']} images, expected at least {min_images}")
            if share < 0.05 or colours < 50:
                failures.append(f"{page}: the screenshot looks blank ({share:.1%} non-background, {colours} colours)")
        for i, page in enumerate(hostile_pages):
            if os.path.exists(page):
                check_hostile_page(b, page, os.path.join(work, f"hostile_{i}.png"), failures)
            else:
                failures.append(f"{page}: no report was written for the tampered directory")
        # The control: a page that runs injected markup is caught.
        ran = check_hostile_page(b, control, os.path.join(work, "control.png"), [])
        if not (ran.get("pwned") and ran.get("injected") and ran.get("handlers")):
            failures.append(f"the control page's injected markup was not caught: {ran}")
        # The negative control: the checks see a broken page.
        state, share, colours, problems = check_page(b, "file://" + bad, os.path.join(work, "broken.png"), failures)
        kinds = {p.split(":")[0].split(".")[0] for p in problems}
        if not ({"request failed", "log"} & kinds) or "console" not in kinds or "exception" not in kinds or state["broken"] != 1:
            failures.append(f"the broken page was not caught: {problems}, broken images {state['broken']}")
    finally:
        b.close()
        shutil.rmtree(profile, ignore_errors=True)
    for f in failures:
        print("FAIL " + f)
    print(f"report_browser: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
