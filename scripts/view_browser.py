#!/usr/bin/env python3
"""Opens a view page (cosim view) in headless Chromium and reports what it shows.

Drives Debian's chromium through its chromedriver over the W3C WebDriver protocol, with
the standard library only (no network: host names resolve nowhere). It does what a
person would do: load the page, seek, play, click a plot, press keys, and reads back
`window.robotView.state()` after each move (docs/view.md); saves the frame as PNG and
records a second of video (the blobs the page offers); then the ticks the page
chooses for ranges from 1e-6 to 1e4 wide (`robotView.ticks`). It prints one JSON object
with those states, the browser's console and the resources the page loaded, and saves two
screenshots: OUT.png after the seek, OUT-end.png at the last frame. The checks are the
caller's (tests/view_browser.rs).

usage: view_browser.py PAGE.html --seek SECONDS --screenshot OUT.png
"""

import argparse
import base64
import json
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

INSTALL = ("needs chromium and its chromedriver: install them with "
           "`sudo apt-get install chromium chromium-driver` (Debian; .ci/run does)")
ELEMENT = "element-6066-11e4-a52e-4f735466cecf"
KEYS = {"End": "\ue010", "ArrowLeft": "\ue012", "]": "]"}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Browser:
    """One chromedriver process and one headless Chromium session."""

    def __init__(self, chromium, chromedriver, profile):
        self.port = free_port()
        self.driver = subprocess.Popen([chromedriver, f"--port={self.port}"],
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.wait_until_ready()
        options = {
            "binary": chromium,
            "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1280,1300", "--force-device-scale-factor=1", "--no-first-run",
                     "--host-resolver-rules=MAP * ~NOTFOUND", f"--user-data-dir={profile}"],
        }
        capabilities = {"browserName": "chrome", "goog:chromeOptions": options,
                        "goog:loggingPrefs": {"browser": "ALL"}}
        answer = self.call("POST", "/session", {"capabilities": {"alwaysMatch": capabilities}})
        self.session = f"/session/{answer['sessionId']}"

    def wait_until_ready(self):
        for _ in range(100):
            try:
                if self.call("GET", "/status").get("ready"):
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise SystemExit("view_browser: chromedriver did not start within 10 s")

    def call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(f"http://127.0.0.1:{self.port}{path}", data=data, method=method,
                                         headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=60) as response:
                return json.loads(response.read())["value"]
        except urllib.error.HTTPError as error:
            raise SystemExit(f"view_browser: {method} {path}: {error.read().decode()}") from error

    def command(self, method, path, body=None):
        return self.call(method, self.session + path, body)

    def script(self, source, *arguments):
        return self.command("POST", "/execute/sync", {"script": source, "args": list(arguments)})

    def state(self):
        return self.script("return window.robotView.state();")

    def click(self, selector):
        """Clicks the element. A click the page intercepts (the element not yet where the
        layout will put it) is tried again, for up to 2 s; any other refusal ends the run."""
        for attempt in range(20):
            found = self.command("POST", "/element", {"using": "css selector", "value": selector})
            try:
                self.command("POST", f"/element/{found[ELEMENT]}/click", {})
                return
            except SystemExit as refused:
                if "element click intercepted" not in str(refused) or attempt == 19:
                    raise
                time.sleep(0.1)

    def press(self, key):
        code = KEYS[key]
        self.command("POST", "/actions", {"actions": [{"type": "key", "id": "keyboard", "actions": [
            {"type": "keyDown", "value": code}, {"type": "keyUp", "value": code}]}]})

    def resources(self):
        """What the page loaded (nothing, for a self-contained page)."""
        return self.script("return performance.getEntriesByType('resource').map(function (e) { return e.name; });")

    def console(self):
        """The browser's console since the last call."""
        return self.command("POST", "/se/log", {"type": "browser"})

    def close(self):
        try:
            self.command("DELETE", "")
        finally:
            self.driver.terminate()
            self.driver.wait(timeout=10)


def save_screenshot(browser, path):
    path.write_bytes(base64.b64decode(browser.command("GET", "/screenshot")))


def observe(browser, page, seek, screenshot):
    """The page's states after each move, in order."""
    browser.command("POST", "/url", {"url": page.resolve().as_uri()})
    report = {"start": browser.state()}
    report["afterSeek"] = browser.script("window.robotView.seek(arguments[0]); return window.robotView.state();", seek)
    save_screenshot(browser, screenshot)
    browser.script("window.robotView.seekFrame(0);")
    browser.click("#play")
    time.sleep(0.6)
    report["playing"] = browser.state()
    browser.click("#play")
    report["paused"] = browser.state()
    browser.script("window.robotView.seekFrame(0);")
    browser.click(".plot")
    report["afterPlotClick"] = browser.state()
    browser.press("End")
    report["afterEnd"] = browser.state()
    save_screenshot(browser, screenshot.with_name(screenshot.stem + "-end.png"))
    browser.press("ArrowLeft")
    report["afterArrowLeft"] = browser.state()
    browser.click("#forward")
    report["afterForward"] = browser.state()
    browser.press("]")
    report["afterFaster"] = browser.state()
    report["png"] = export(browser, "#save-png", ".png")
    browser.script("window.robotView.seekFrame(0);")
    browser.click("#record")
    time.sleep(1.0)
    report["recording"] = browser.state()
    report["video"] = export(browser, "#record", ".webm")
    report["ticks"] = [{"range": r, "ticks": browser.script("return window.robotView.ticks(arguments[0], arguments[1]);", *r)}
                       for r in tick_ranges()]
    return with_page_log(browser, report)


def with_page_log(browser, report):
    """`report` with what the page wrote to its console and the resources it loaded, which
    every browser script reports for the caller to check (no errors, nothing from the network)."""
    report["console"] = browser.console()
    report["resources"] = browser.resources()
    return report


def export(browser, button, suffix):
    """Clicks an export button; what the page offered for download (its blob), once it has."""
    browser.click(button)
    for _ in range(100):
        exported = browser.state().get("exported")
        if exported and exported["name"].endswith(suffix):
            return exported
        time.sleep(0.1)
    return None


def tick_ranges():
    """Ranges from 1e-6 to 1e4 wide, symmetric, one-sided either way, and off zero."""
    ranges = []
    for exponent in range(-6, 5):
        for mantissa in (1, 1.5, 2.5, 4, 7):
            span = mantissa * 10.0 ** exponent
            ranges += [[-span / 2, span / 2], [0, span], [-span, 0], [3.3 * span, 4.3 * span]]
    return ranges


def main():
    run_script(__doc__, "--seek", float, observe)


def run_script(doc, option, kind, observe_page):
    """The command line `PAGE OPTION VALUE --screenshot OUT.png` of a browser script: prints
    the JSON report of `observe_page(browser, page, value, screenshot)`."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("page", type=Path)
    parser.add_argument(option, type=kind, required=True)
    parser.add_argument("--screenshot", type=Path, required=True)
    args = parser.parse_args()
    value = getattr(args, option.lstrip("-"))
    report = in_browser(lambda browser: observe_page(browser, args.page, value, args.screenshot))
    json.dump(report, sys.stdout, indent=1)


def in_browser(observe_page):
    """What `observe_page(browser)` returns, in a fresh headless Chromium."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    chromedriver = shutil.which("chromedriver")
    if not chromium or not chromedriver:
        missing = " and ".join(n for n, p in (("chromium", chromium), ("chromedriver", chromedriver)) if not p)
        sys.exit(f"view_browser: {missing} not found: the view's browser test {INSTALL}")
    with tempfile.TemporaryDirectory(prefix="view-browser-") as profile:
        browser = Browser(chromium, chromedriver, profile)
        try:
            return observe_page(browser)
        finally:
            browser.close()


if __name__ == "__main__":
    main()
