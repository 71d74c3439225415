#!/usr/bin/env python3
"""Opens a view page (cosim view or view-sweep) in headless Chromium and reports whether any text of its data ran as script.

The same WebDriver client as scripts/view_browser.py (standard library only, no network).
It loads the page, waits WAIT seconds (for an image's onerror or an SVG's onload to
fire), hovers the first cell of a sweep's page (its tooltip), and prints one JSON object:
the document's title, `window.pwned` (the hostile names of tests/view_browser.rs set it),
which view object the page's script made (none: the script did not run, a blank page),
the page's text, the console and the resources loaded. The checks are the caller's.

usage: hostile_browser.py PAGE.html --wait SECONDS --screenshot OUT.png
"""

import time

from sweep_browser import move_to
from view_browser import run_script, save_screenshot, with_page_log


def observe(browser, page, wait, screenshot):
    browser.command("POST", "/url", {"url": page.resolve().as_uri()})
    time.sleep(wait)
    kind = browser.script("return window.robotView ? 'run' : window.sweepView ? 'sweep' : null;")
    report = {"view": kind}
    if kind == "sweep":
        cells = browser.script("return window.sweepView.state().drawnCells;")
        move_to(browser, cells[0]["centre"])
        report["tooltip"] = browser.script("return window.sweepView.state().tooltip;")
        time.sleep(wait)
    save_screenshot(browser, screenshot)
    report.update(browser.script(
        "return {title: document.title, pwned: window.pwned === undefined ? null : String(window.pwned),"
        " text: document.body.innerText,"
        " elements: Array.from(document.querySelectorAll('img, svg, iframe, object, embed')).length};"))
    return with_page_log(browser, report)


def main():
    run_script(__doc__, "--wait", float, observe)


if __name__ == "__main__":
    main()
