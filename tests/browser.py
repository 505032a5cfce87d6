"""Open a page in headless Chromium over the DevTools protocol (a pipe, no extra packages) and
collect console errors, uncaught exceptions, failed requests and requests for anything else."""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
import time

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--remote-debugging-pipe"]


def chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class _Pipe:
    def __init__(self, write_fd: int, read_fd: int):
        self.write_fd, self.read_fd, self.buffer, self.next_id = write_fd, read_fd, b"", 0
        self.events: list[dict] = []

    def send(self, method: str, params: dict | None = None, session: str | None = None) -> int:
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.write_fd, json.dumps(message).encode() + b"\0")
        return self.next_id

    def read(self, timeout: float) -> dict | None:
        deadline = time.monotonic() + timeout
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.read_fd], [], [], left)[0]:
                return None
            chunk = os.read(self.read_fd, 1 << 16)
            if not chunk:
                return None
            self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(raw)

    def call(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float = 20.0) -> dict:
        wanted = self.send(method, params, session)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            message = self.read(deadline - time.monotonic())
            if message is None:
                break
            if message.get("id") == wanted:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})
            self.events.append(message)
        raise TimeoutError(method)

    def wait_for(self, method: str, timeout: float) -> bool:
        if any(e.get("method") == method for e in self.events):
            return True
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            message = self.read(deadline - time.monotonic())
            if message is None:
                return False
            self.events.append(message)
            if message.get("method") == method:
                return True
        return False


class Page:
    """A page open in headless Chromium: ``call`` sends DevTools commands to its session."""

    def __init__(self, pipe: _Pipe, session: str, loaded: bool):
        self.pipe, self.session, self.loaded = pipe, session, loaded

    def call(self, method: str, params: dict | None = None, timeout: float = 60.0) -> dict:
        return self.pipe.call(method, params, self.session, timeout)

    def evaluate(self, expression: str):
        """The JSON value of a JavaScript expression evaluated in the page."""
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True})
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression[:60]}: {result['exceptionDetails']}")
        return result["result"].get("value")


@contextlib.contextmanager
def open_page(path: str, width: int = 1280, height: int = 900, settle: float = 1.0):
    """Open ``path`` in headless Chromium at ``width`` x ``height`` CSS px; yields a Page."""
    binary = chromium()
    if binary is None:
        raise FileNotFoundError("chromium")
    url = "file://" + os.path.abspath(path)
    to_browser, browser_in = os.pipe()
    browser_out, from_browser = os.pipe()

    def wire():  # Chromium reads commands on fd 3 and writes replies on fd 4
        high_in = fcntl.fcntl(to_browser, fcntl.F_DUPFD, 10)  # out of the way of 3 and 4
        high_out = fcntl.fcntl(from_browser, fcntl.F_DUPFD, 10)
        os.dup2(high_in, 3)  # os.dup2 makes the copies inheritable across exec
        os.dup2(high_out, 4)

    with tempfile.TemporaryDirectory() as profile:
        proc = subprocess.Popen([binary, *FLAGS, f"--user-data-dir={profile}", "about:blank"],
                                preexec_fn=wire, close_fds=False, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        os.close(to_browser)
        os.close(from_browser)
        pipe = _Pipe(browser_in, browser_out)
        try:
            target = pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = pipe.call("Target.attachToTarget",
                                {"targetId": target, "flatten": True})["sessionId"]
            for domain in ("Runtime", "Log", "Network", "Page"):
                pipe.call(f"{domain}.enable", session=session)
            pipe.call("Emulation.setDeviceMetricsOverride",
                      {"width": width, "height": height, "deviceScaleFactor": 1,
                       "mobile": False}, session=session)
            pipe.call("Page.navigate", {"url": url}, session=session)
            loaded = pipe.wait_for("Page.loadEventFired", 60.0)
            pipe.wait_for("never", settle)
            yield Page(pipe, session, loaded)
        finally:
            try:
                pipe.send("Browser.close")
                proc.wait(timeout=10)
            except (subprocess.TimeoutExpired, OSError):
                proc.kill()
                proc.wait()
            os.close(browser_in)
            os.close(browser_out)


def page_problems(path: str, settle: float = 1.0) -> list[str]:
    """Load ``path`` and list every console error, exception, failed or foreign request."""
    url = "file://" + os.path.abspath(path)
    with open_page(path, settle=settle) as page:
        loaded, events = page.loaded, page.pipe.events
    problems = [] if loaded else ["the page never fired its load event"]
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            problems.append(f"console error: {params.get('args')}")
        elif method == "Runtime.exceptionThrown":
            problems.append(f"exception: {params.get('exceptionDetails')}")
        elif method == "Log.entryAdded" and params["entry"].get("level") == "error":
            problems.append(f"log error: {params['entry'].get('text')}")
        elif method == "Network.loadingFailed":
            problems.append(f"failed request: {params.get('errorText')}")
        elif method == "Network.requestWillBeSent":
            requested = params["request"]["url"]
            if requested != url and not requested.startswith(("data:", "about:")):
                problems.append(f"request for {requested}")
    return problems


SVG_TEXT_SIZES = """Array.from(document.querySelectorAll('svg text')).filter(
  t => t.getBoundingClientRect().height > 0 && t.textContent.trim()).map(t => {
    const m = t.getScreenCTM();
    return [t.textContent.trim(), parseFloat(getComputedStyle(t).fontSize) * Math.hypot(m.a, m.b)];
  })"""

BROKEN_LINKS = """(sel => Array.from(document.querySelectorAll(sel + ' a[href]')).filter(a =>
  !a.getAttribute('href').startsWith('#') ||
  !document.getElementById(decodeURIComponent(a.getAttribute('href').slice(1))))
  .map(a => a.getAttribute('href')))"""


def svg_text_sizes(page: Page) -> list[tuple[str, float]]:
    """Every visible SVG text of the page and its rendered font size [CSS px]."""
    return [(text, size) for text, size in page.evaluate(SVG_TEXT_SIZES)]


def print_pdf(page: Page, margin_inches: float = 0.5) -> bytes:
    """The page printed to A4 PDF with print media, with a document outline of its headings."""
    import base64

    result = page.call("Page.printToPDF", {
        "paperWidth": 8.27, "paperHeight": 11.69, "marginTop": margin_inches,
        "marginBottom": margin_inches, "marginLeft": margin_inches, "marginRight": margin_inches,
        "printBackground": True, "generateDocumentOutline": True}, timeout=120.0)
    return base64.b64decode(result["data"])


def pdf_headings(pdf: bytes) -> list[dict]:
    """Title, page number (from 1) and top y [pt, from the page's bottom] of each heading in
    a Chromium PDF's outline (Skia writes outline items as plain, uncompressed objects)."""
    import re

    nodes = {int(m.group(1)): [int(k) for k in re.findall(rb"(\d+) 0 R", m.group(2))]
             for m in re.finditer(rb"(\d+) 0 obj\s*<</Type /Pages\b[^>]*?/Kids \[([^\]]*)\]", pdf)}
    children = {k for kids in nodes.values() for k in kids}

    def leaves(node: int) -> list[int]:
        return [leaf for kid in nodes[node] for leaf in leaves(kid)] if node in nodes else [node]

    pages = [leaf for root in nodes if root not in children for leaf in leaves(root)]
    order = {ref: i + 1 for i, ref in enumerate(pages)}
    headings = []
    for found in re.finditer(rb"/Title \(([^\n]*?)\)\s*/Dest \[(\d+) 0 R "
                             rb"/XYZ (-?[\d.]+) (-?[\d.]+)", pdf, re.S):
        if int(found.group(2)) in order:
            headings.append({"title": found.group(1).decode("latin-1").replace("\\", ""),
                             "page": order[int(found.group(2))], "y": float(found.group(4))})
    return sorted(headings, key=lambda h: (h["page"], -h["y"]))

OVERLAPPING_TEXTS = """Array.from(document.querySelectorAll('figure svg')).flatMap((svg, k) => {
  const boxes = Array.from(svg.querySelectorAll('text')).map(t => [t.textContent.trim(),
    t.getBoundingClientRect()]).filter(([s, b]) => s && b.width > 0 && b.height > 0);
  const hits = [];
  for (let i = 0; i < boxes.length; i++) for (let j = i + 1; j < boxes.length; j++) {
    const a = boxes[i][1], b = boxes[j][1];
    const w = Math.min(a.right, b.right) - Math.max(a.left, b.left);
    const h = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
    if (w > %(slack)s && h > %(slack)s) hits.push([svg.closest('figure').id || k,
                                                   boxes[i][0], boxes[j][0]]);
  }
  return hits;
})"""


def overlapping_texts(page: Page, slack_px: float = 2.0) -> list[list]:
    """Pairs of texts in one figure whose rendered boxes overlap by more than ``slack_px``."""
    return page.evaluate(OVERLAPPING_TEXTS % {"slack": slack_px})
