#!/usr/bin/env python3
"""Opens a sweep's view page (cosim view-sweep) in headless Chromium and reports what it shows.

The same WebDriver client as scripts/view_browser.py (standard library only, no network).
It loads the page, reads `window.sweepView.state()`, moves the mouse onto the centre of
the cell of run HOVER and reads the state again (the tooltip), saves a screenshot, reads
the state with the log colour scale and as a line plot over x, then clicks that cell (its
tooltip pinned), its "Copy command" button (what was copied) and its "Open the view" link,
and reports the page it opened (a run's view: `window.robotView`, its link back). It
prints one JSON object with those states, the console and the resources loaded; the
checks are the caller's (tests/view_browser.rs). With --hover -1 it reports the first
state alone (a scatter's test).

usage: sweep_browser.py PAGE.html --hover RUN --screenshot OUT.png
"""

import time

from view_browser import run_script, save_screenshot, with_page_log


def state(browser):
    return browser.script("return window.sweepView.state();")


def move_to(browser, point):
    browser.command("POST", "/actions", {"actions": [{"type": "pointer", "id": "mouse", "actions": [
        {"type": "pointerMove", "duration": 0, "origin": "viewport", "x": point["x"], "y": point["y"]}]}]})


def click_at_mouse(browser):
    browser.command("POST", "/actions", {"actions": [{"type": "pointer", "id": "mouse", "actions": [
        {"type": "pointerDown", "button": 0}, {"type": "pointerUp", "button": 0}]}]})


def observe(browser, page, hover, screenshot):
    browser.command("POST", "/url", {"url": page.resolve().as_uri()})
    report = {"start": state(browser)}
    if hover < 0:
        save_screenshot(browser, screenshot)
        return with_page_log(browser, report)
    cell = next(c for c in report["start"]["drawnCells"] if c["run"] == hover)
    move_to(browser, cell["centre"])
    report["hovered"] = state(browser)
    save_screenshot(browser, screenshot)
    report["log"] = browser.script("window.sweepView.setLog(true); return window.sweepView.state();")
    start = report["start"]
    report["line"] = browser.script("window.sweepView.setLog(false); window.sweepView.show(arguments[0], arguments[1], null);"
                                    " return window.sweepView.state();", start["metric"], start["x"])
    browser.script("window.sweepView.show(arguments[0], arguments[1], arguments[2]);",
                   start["metric"], start["x"], start["y"])
    move_to(browser, cell["centre"])
    click_at_mouse(browser)
    report["pinned"] = state(browser)
    browser.click("#copy")
    for _ in range(50):
        if state(browser)["copied"] is not None:
            break
        time.sleep(0.1)
    report["copied"] = state(browser)["copied"]
    with_page_log(browser, report)
    browser.click("#open")
    report["opened"] = browser.script(
        "return {url: window.location.href, rows: window.robotView ? window.robotView.state().rows : null,"
        " sweepLink: (document.querySelector('#sweep-link a') || {getAttribute: () => null}).getAttribute('href')};")
    report["openedConsole"] = browser.console()
    return report


def main():
    run_script(__doc__, "--hover", int, observe)


if __name__ == "__main__":
    main()
