#!/usr/bin/env python3
"""Opens a view page of compared runs (cosim view a.csv b.csv) in headless Chromium and reports what it shows.

The same WebDriver client as scripts/view_browser.py (standard library only, no network).
It loads the page, seeks to SECONDS and reads `window.robotView.state()` (the compared
runs, their legend, the magnified inset of the base), saves a screenshot, then zooms the
stage in twice and reads the state again. It prints one JSON object with those states,
the console and the resources loaded; the checks are the caller's (tests/view_browser.rs).

usage: compare_browser.py PAGE.html --seek SECONDS --screenshot OUT.png
"""

from view_browser import run_script, save_screenshot, with_page_log


def observe(browser, page, seek, screenshot):
    browser.command("POST", "/url", {"url": page.resolve().as_uri()})
    report = {"afterSeek": browser.script("window.robotView.seek(arguments[0]); return window.robotView.state();", seek)}
    save_screenshot(browser, screenshot)
    report["zoomed"] = browser.script("window.robotView.zoomBy(2); return window.robotView.state();")
    return with_page_log(browser, report)


def main():
    run_script(__doc__, "--seek", float, observe)


if __name__ == "__main__":
    main()
