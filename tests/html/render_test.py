#!/usr/bin/env python3
"""The HTML report is one self-contained, well-formed page that Chromium renders with its figures.

usage: render_test.py LEVERARM solve|simulate|suggest PROJECT.yaml

1. `leverarm solve PROJECT --report OUT.html` writes it (exit 0 or 1); `simulate` writes the
   Monte Carlo page (500 trials, with a blunder per trial), `suggest` the page of
   `plan --suggest`;
2. html.parser reads it: every element closed in order, no script, no external resource
   (src/href to a network or file, @import, url(...));
3. headless Chromium (Debian's chromium) renders it to a PNG, decoded here with zlib: the page
   is not blank, and its figures are there (enough pixels neither white nor the page's text
   grey, i.e. the coloured marks of the SVG figures).
"""
import html.parser
import os
import struct
import subprocess
import sys
import tempfile
import zlib

VOID = {"meta", "br", "img", "input", "link", "hr", "wbr", "source", "area", "base", "col", "embed",
        "param", "track", "rect", "line", "circle", "ellipse", "polygon", "path", "stop"}


class Checker(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.stack, self.errors, self.svgs = [], [], 0

    def handle_starttag(self, tag, attrs):
        if tag == "script":
            self.errors.append("a <script> element")
        if tag == "svg":
            self.svgs += 1
        for name, value in attrs:
            if name in ("src", "href") and value and not value.startswith("#"):
                self.errors.append(f"<{tag} {name}={value}>: an external resource")
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.stack.pop()

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1][0] != tag:
            self.errors.append(f"</{tag}> at line {self.getpos()[0]} closes "
                               f"{self.stack[-1] if self.stack else 'nothing'}")
            return
        self.stack.pop()

    def handle_data(self, data):
        for bad in ("@import", "url("):
            if bad in data:
                self.errors.append(f"{bad} in the page's text or style")


def png_pixels(path):
    """(width, height, rows of RGB(A) bytes) of an 8-bit RGB or RGBA PNG."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, color = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and color in (2, 6), f"PNG depth {depth} colour type {color}"
            channels = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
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
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, channels, rows


# Per mode: the command's arguments and the headings its page must have.
MODES = {
    "solve": (["solve"], ["SHA-256", "Lever arms", "Geometry", "Tests of the observations", "Residuals per station"]),
    "simulate": (["simulate", "--trials", "500", "--seed", "1", "--blunder", "1"],
                 ["SHA-256", "Lever arms", "Monte Carlo: 500 trials", "the bars follow the red line",
                  "One blunder of 1.00 MDB"]),
    "suggest": (["plan", "--suggest"], ["SHA-256", "Lever arms", "Where to set up (candidates)", "at R"]),
}


def main():
    leverarm, mode, project = sys.argv[1], sys.argv[2], sys.argv[3]
    command, needed_headings = MODES[mode]
    with tempfile.TemporaryDirectory() as tmp:
        page = os.path.join(tmp, "report.html")
        run = subprocess.run([leverarm, command[0], project] + command[1:] + ["--report", page, "-q"],
                             capture_output=True, text=True)
        assert run.returncode in (0, 1), f"exit {run.returncode}: {run.stderr}"
        text = open(page, encoding="utf-8").read()
        checker = Checker()
        checker.feed(text)
        checker.close()
        assert not checker.errors, "\n".join(checker.errors)
        assert not checker.stack, f"unclosed: {checker.stack}"
        # solve: plan and side views, |w| and residual charts; a plan page has no tests to chart,
        # its own figure instead (the σ0 histogram, the candidates' plan view).
        assert checker.svgs >= (4 if mode == "solve" else 3), f"{checker.svgs} figures"
        for needed in needed_headings:
            assert needed in text, f"no '{needed}'"

        png = os.path.join(tmp, "report.png")
        chromium = subprocess.run(
            ["chromium", "--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp}/profile",
             f"--screenshot={png}", "--window-size=1200,2400", "file://" + page],
            capture_output=True, text=True, timeout=120)
        assert chromium.returncode == 0 and os.path.exists(png), f"chromium: {chromium.returncode} {chromium.stderr}"
        width, height, channels, rows = png_pixels(png)
        coloured = 0
        for row in rows:
            for x in range(0, width * channels, channels):
                r, g, b = row[x], row[x + 1], row[x + 2]
                if max(r, g, b) - min(r, g, b) > 60:  # a saturated colour: a figure's mark, not text
                    coloured += 1
        total = width * height
        print(f"{width}x{height} px, {coloured} coloured ({100.0 * coloured / total:.2f} %)")
        # The solve and Monte Carlo pages fill bars and ellipses (measured 1.6 %); the candidates'
        # page only marks points (measured 0.1 %): either is far above a blank page's 0.
        assert coloured > (0.0005 if mode == "suggest" else 0.002) * total, "the page renders without its figures"


if __name__ == "__main__":
    main()
