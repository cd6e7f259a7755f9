#!/usr/bin/env python3
"""Checks a report of `thermomap report RUN --out REPORT` independently of thermomap:
the HTML parsed (its anomaly table equals RUN/anomalies.json; every image it references exists
and is a non-empty PNG), Chromium renders it (a screenshot of the first page shows the
overview's pixels, not a blank page) and pdftotext finds every anomaly's id and maximum
temperature in REPORT/report.pdf. With --expect-none: the report says there are no anomalies.
With --compare: the change table lists every anomaly of both runs once.
Exit status 0 when all hold; otherwise the failures, one per line."""
import argparse
import html.parser
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read_png  # noqa: E402


class Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.tables, self.images, self.ids, self.text = {}, [], set(), []
        self._table, self._row, self._cell = None, None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "table":
            self._table = a.get("id", "")
            self.tables.setdefault(self._table, [])
        elif tag == "tr" and self._table is not None:
            self._row = {"attrs": a, "cells": []}
        elif tag in ("td", "th") and self._row is not None:
            self._cell = ""
        elif tag == "img":
            self.images.append(a.get("src", ""))

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._row is not None and self._cell is not None:
            self._row["cells"].append(self._cell.strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            if self._row["attrs"].get("data-id") or self._table == "change-table":
                self.tables[self._table].append(self._row)
            self._row = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data
        self.text.append(data)


def check_table(page, anomalies, fail):
    rows = page.tables.get("anomaly-table", [])
    if len(rows) != len(anomalies):
        fail(f"anomaly table: {len(rows)} rows, anomalies.json has {len(anomalies)}")
        return
    for row, a in zip(rows, anomalies):
        c = row["cells"]
        want = [str(a["id"]), a["kind"] + (" line" if a.get("shape") == "line" else " region")]
        if c[:2] != want:
            fail(f"anomaly {a['id']}: table row starts {c[:2]}, anomalies.json says {want}")
        for col, key in ((3, 0), (4, 1), (5, 2)):
            if abs(float(c[col]) - a["centroid"][key]) > 0.006:
                fail(f"anomaly {a['id']}: coordinate {c[col]} != {a['centroid'][key]:.3f}")
        if abs(float(c[6]) - a["area_m2"]) > 0.006:
            fail(f"anomaly {a['id']}: area {c[6]} != {a['area_m2']}")
        if c[7] != f"{a['max_temperature_C']:.1f}":
            fail(f"anomaly {a['id']}: max {c[7]} != {a['max_temperature_C']:.1f}")
        if c[8] != f"{a['mean_temperature_C']:.1f}":
            fail(f"anomaly {a['id']}: mean {c[8]} != {a['mean_temperature_C']:.1f}")
        if int(c[13]) != a["views"]:
            fail(f"anomaly {a['id']}: observations {c[13]} != {a['views']}")


def check_images(page, report, fail):
    if not page.images:
        fail("the page shows no image")
    for src in page.images:
        if src.startswith(("http:", "https:", "//")):
            fail(f"image {src}: needs the network")
            continue
        path = os.path.join(report, src)
        if not os.path.isfile(path) or os.path.getsize(path) == 0:
            fail(f"image {src}: missing or empty")
            continue
        with open(path, "rb") as f:
            if f.read(8) != b"\x89PNG\r\n\x1a\n":
                fail(f"image {src}: not a PNG")


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        for d in os.environ.get("PATH", "/usr/bin").split(":"):
            p = os.path.join(d, name)
            if os.access(p, os.X_OK):
                return p
    return None


def check_screenshot(report, fail):
    browser = chromium()
    if not browser:
        fail("chromium not found")
        return
    with tempfile.TemporaryDirectory() as tmp:
        shot = os.path.join(tmp, "page.png")
        subprocess.run([browser, "--headless=new", "--disable-gpu", "--no-sandbox", f"--user-data-dir={tmp}/profile",
                        "--window-size=1000,1400", "--hide-scrollbars", f"--screenshot={shot}",
                        "file://" + os.path.abspath(os.path.join(report, "index.html"))],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=180, check=False)
        if not os.path.isfile(shot):
            fail("chromium wrote no screenshot")
            return
        w, h, rows = read_png(shot)
        # The overview renders on the dark grey background (32, 32, 32) of thermomap's snapshots.
        dark = sum(1 for r in rows for p in r if max(abs(v - 32) for v in p) <= 12)
        if dark < 0.15 * w * h:
            fail(f"screenshot: {dark} of {w * h} pixels of the overview's background; a blank page?")


def check_pdf(report, anomalies, expect_none, fail):
    pdf = os.path.join(report, "report.pdf")
    if not os.path.isfile(pdf):
        fail("no report.pdf")
        return
    text = subprocess.run(["pdftotext", "-layout", pdf, "-"], capture_output=True, text=True, check=True).stdout
    for a in anomalies:
        if f"Anomaly {a['id']}:" not in text:
            fail(f"PDF: no section 'Anomaly {a['id']}:'")
        if f"{a['max_temperature_C']:.1f}" not in text:
            fail(f"PDF: anomaly {a['id']}'s maximum {a['max_temperature_C']:.1f} not found")
    if expect_none and "No anomalies were found" not in text:
        fail("PDF: does not say that no anomalies were found")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("report")
    ap.add_argument("--expect-none", action="store_true")
    ap.add_argument("--compare")
    ap.add_argument("--no-browser", action="store_true", help="skip the Chromium screenshot and the PDF")
    a = ap.parse_args()
    failures = []
    fail = failures.append
    anomalies = json.load(open(os.path.join(a.run, "anomalies.json")))["anomalies"]
    page = Page()
    page.feed(open(os.path.join(a.report, "index.html"), encoding="utf-8").read())
    if a.expect_none:
        if anomalies:
            fail(f"--expect-none, but anomalies.json has {len(anomalies)}")
        if "no-anomalies" not in page.ids or "anomaly-table" in page.tables:
            fail("the page does not say that no anomalies were found")
    else:
        check_table(page, anomalies, fail)
    check_images(page, a.report, fail)
    if a.compare:
        other = json.load(open(os.path.join(a.compare, "anomalies.json")))["anomalies"]
        rows = page.tables.get("change-table", [])[1:]  # the header row first
        now = sorted(int(r["cells"][2]) for r in rows if r["cells"][2].isdigit())
        before = sorted(int(r["cells"][3]) for r in rows if r["cells"][3].isdigit())
        if now != sorted(x["id"] for x in anomalies) or before != sorted(x["id"] for x in other):
            fail(f"change table: ids now {now}, before {before}; the runs have {len(anomalies)} and {len(other)}")
        if "Time of day: this run is" not in "".join(page.text):
            fail("the comparison does not state the time-of-day difference")
    if not a.no_browser:
        check_screenshot(a.report, fail)
        check_pdf(a.report, anomalies, a.expect_none, fail)
    for f in failures:
        print(f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
