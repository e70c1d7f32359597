"""Check ``reports/index.html`` in headless Chromium at a 1280 px wide viewport.

Renders the page, writes a screenshot, and reports the page's size in bytes against
:data:`betaverify.report.html.PAGE_BUDGET` and the document's ``scrollWidth`` against the
viewport's width; lists the widest elements that stick out of the page, if any. Exits 1 if the
page scrolls sideways or is over budget, 2 if it cannot be checked (no Chromium, no page).

``--rebuild`` first renders the page from the Markdown reports and figures already in the
reports folder (as ``betaverify report`` would, without checking any claim) into a fresh
temporary folder beside a link to the figures, and checks that one: a look at a change of
:mod:`betaverify.report.html` without regenerating the reports.

Chromium is driven over the DevTools protocol on a pipe (``--remote-debugging-pipe``: its
fds 3 and 4), so neither a WebSocket client nor a debugging port is needed. Run as root it
needs ``--no-sandbox``; the background-networking flags keep it from trying connections
that a closed network refuses.

    .venv/bin/python experiments/check_index_html.py [PAGE] [--rebuild] [--screenshot PNG]
        [--at CSS-SELECTOR] [--height 1000] [--full-page]

``--at`` scrolls the element to the top of the viewport before the screenshot (e.g.
``--at '#figures'`` for the index's gallery); ``--full-page`` captures the whole page instead.
"""

from __future__ import annotations

import argparse
import base64
import fcntl
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from betaverify.report.html import PAGE_BUDGET, render_html  # noqa: E402

WIDTH = 1280
CHROMIUM = "chromium"
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--remote-debugging-pipe",
]
# A hung browser must not hang the check: no single protocol step here takes long.
STEP_TIMEOUT = 60.0

# Measured in the page: the widths, and the outermost elements whose right edge passes the
# viewport without an ancestor that clips or scrolls them (those are what scroll the page).
MEASURE = """(() => {
  const root = document.documentElement, limit = root.clientWidth;
  const clips = el => { for (let a = el.parentElement; a; a = a.parentElement) {
      const o = getComputedStyle(a).overflowX; if (o !== 'visible') return a !== root && a !== document.body; }
    return false; };
  const wide = [];
  for (const el of document.body.querySelectorAll('*')) {
    if (wide.length && wide[wide.length - 1].contains(el)) continue;  // document order: inside the last one
    if (el.getBoundingClientRect().right > limit + 0.5 && !clips(el)) wide.push(el);
  }
  const describe = el => ({tag: el.tagName.toLowerCase(), id: el.id || (el.closest('[id]') || {}).id || '',
    right: Math.round(el.getBoundingClientRect().right), text: (el.textContent || '').trim().slice(0, 80)});
  return {scrollWidth: root.scrollWidth, clientWidth: limit, innerWidth: window.innerWidth,
          scrollHeight: root.scrollHeight, wide: wide.slice(0, 12).map(describe), nWide: wide.length};
})()"""

# Lazy images load once scrolled into view; the screenshot waits for those in view.
IMAGES_IN_VIEW = """new Promise(done => {
  const start = performance.now();
  const poll = () => {
    const pending = [...document.images].filter(img => { const r = img.getBoundingClientRect();
      return r.bottom > 0 && r.top < innerHeight && !img.complete; });
    if (!pending.length || performance.now() - start > 10000) done(pending.length); else setTimeout(poll, 50);
  };
  poll();
})"""


class Browser:
    """Headless Chromium and one page, over the DevTools protocol on a pipe."""

    def __init__(self, profile: Path):
        commands_r, self._commands = os.pipe()
        self._replies, replies_w = os.pipe()

        def onto_3_and_4() -> None:  # in the child: its protocol ends must be fds 3 and 4
            read_end = fcntl.fcntl(commands_r, fcntl.F_DUPFD, 10)
            write_end = fcntl.fcntl(replies_w, fcntl.F_DUPFD, 10)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        binary = shutil.which(CHROMIUM)
        if binary is None:
            raise FileNotFoundError("chromium is not installed (apt-get install -y chromium)")
        self.process = subprocess.Popen(
            [binary, *FLAGS, f"--user-data-dir={profile}", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            preexec_fn=onto_3_and_4, close_fds=False,
        )
        os.close(commands_r)
        os.close(replies_w)
        self._buffer = b""
        self._next_id = 0
        self._events: list[dict] = []
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.send("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]

    def _message(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            if time.monotonic() > deadline:
                raise TimeoutError("chromium did not answer")
            chunk = os.read(self._replies, 1 << 20)
            if not chunk:
                raise ConnectionError("chromium closed the protocol pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method: str, session: str | None = None, **params) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        os.write(self._commands, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + STEP_TIMEOUT
        while True:
            reply = self._message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self._events.append(reply)

    def page(self, method: str, **params) -> dict:
        return self.send(method, session=self.session, **params)

    def wait_for(self, event: str) -> None:
        deadline = time.monotonic() + STEP_TIMEOUT
        while True:
            for i, message in enumerate(self._events):
                if message.get("method") == event:
                    del self._events[: i + 1]
                    return
            self._events.append(self._message(deadline))

    def evaluate(self, expression: str):
        result = self.page("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"in the page: {result['exceptionDetails']}")
        return result["result"].get("value")

    def close(self) -> None:
        try:
            self.send("Browser.close")
        except (OSError, RuntimeError, TimeoutError, ConnectionError):
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._commands)
        os.close(self._replies)


def rebuild(reports: Path, into: Path) -> Path:
    """``index.html`` rendered from ``reports``' Markdown and figures, written to ``into``."""
    from betaverify.report import previous_figures
    from betaverify.report.markdown import PAPER_REPORTS

    names = ["index.md", *PAPER_REPORTS.values(), "coverage.md"]  # render_reports' order
    documents = {n: (reports / n).read_text(encoding="utf-8") for n in names if (reports / n).is_file()}
    (into / "figures").symlink_to((reports / "figures").resolve(), target_is_directory=True)
    page = into / "index.html"
    page.write_text(render_html(documents, previous_figures(reports)), encoding="utf-8")
    return page


def check(page: Path, screenshot: Path, at: str | None, height: int, full_page: bool) -> int:
    size = page.stat().st_size
    with tempfile.TemporaryDirectory(prefix="check-index-html-") as profile:
        browser = Browser(Path(profile))
        try:
            browser.page("Emulation.setDeviceMetricsOverride", width=WIDTH, height=height,
                         deviceScaleFactor=1, mobile=False)
            browser.page("Page.enable")
            browser.page("Page.navigate", url=page.resolve().as_uri())
            browser.wait_for("Page.loadEventFired")
            measured = browser.evaluate(MEASURE)
            if at:
                found = browser.evaluate(f"(() => {{ const el = document.querySelector({json.dumps(at)});"
                                         " if (el) el.scrollIntoView(); return !!el; })()")
                if not found:
                    print(f"--at {at}: no such element; the screenshot shows the top", file=sys.stderr)
            browser.evaluate(IMAGES_IN_VIEW)
            shot = browser.page("Page.captureScreenshot", format="png", captureBeyondViewport=full_page,
                                **({"clip": {"x": 0, "y": 0, "width": WIDTH, "height": measured["scrollHeight"],
                                             "scale": 1}} if full_page else {}))
        finally:
            browser.close()
    screenshot.parent.mkdir(parents=True, exist_ok=True)
    screenshot.write_bytes(base64.b64decode(shot["data"]))

    scrolls = measured["scrollWidth"] > measured["clientWidth"]
    big = size > PAGE_BUDGET
    print(f"page:        {page}")
    print(f"size:        {size} bytes ({size / 2**20:.2f} MiB; budget {PAGE_BUDGET} bytes) "
          f"{'OVER BUDGET' if big else 'ok'}")
    print(f"scrollWidth: {measured['scrollWidth']} px, viewport {measured['clientWidth']} px "
          f"(innerWidth {measured['innerWidth']}) {'SCROLLS SIDEWAYS' if scrolls else 'ok'}")
    print(f"height:      {measured['scrollHeight']} px")
    for el in measured["wide"]:
        print(f"  sticks out to {el['right']} px: <{el['tag']}> in #{el['id']}: {el['text']!r}")
    if measured["nWide"] > len(measured["wide"]):
        print(f"  ... {measured['nWide'] - len(measured['wide'])} more")
    print(f"screenshot:  {screenshot}")
    return 1 if scrolls or big else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("page", nargs="?", type=Path, default=ROOT / "reports" / "index.html",
                        help="the page to check (with --rebuild: its folder's reports are rendered anew)")
    parser.add_argument("--rebuild", action="store_true",
                        help="render the page from the reports' Markdown into a temporary folder first")
    parser.add_argument("--screenshot", type=Path, default=Path(tempfile.gettempdir()) / "index-html-1280.png")
    parser.add_argument("--at", help="CSS selector of the element to scroll to the top before the screenshot")
    parser.add_argument("--height", type=int, default=1000, help="viewport height in px")
    parser.add_argument("--full-page", action="store_true", help="capture the whole page")
    args = parser.parse_args(argv)
    try:
        if args.rebuild:
            with tempfile.TemporaryDirectory(prefix="index-html-") as folder:
                page = rebuild(args.page.parent, Path(folder))
                print(f"rebuilt from {args.page.parent}/*.md")
                return check(page, args.screenshot, args.at, args.height, args.full_page)
        if not args.page.is_file():
            print(f"no page at {args.page}", file=sys.stderr)
            return 2
        return check(args.page, args.screenshot, args.at, args.height, args.full_page)
    except (FileNotFoundError, ConnectionError, TimeoutError, RuntimeError) as error:
        print(f"cannot check the page: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
