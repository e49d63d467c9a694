#!/usr/bin/env python3
"""Checks a report.html (engine/processing/report_html.hpp) with parsers
other than the writer: the page's tags balance under html.parser (void
elements aside), every <svg> is well-formed XML (xml.dom.minidom) and each
has a drawn <path>/<polyline> with finite coordinates. Prints the plot names
(data-plot), one a line; exits 1 naming the first fault."""
import math
import re
import sys
import xml.dom.minidom
from html.parser import HTMLParser

VOID = {"meta", "br", "hr", "img", "input", "link", "area", "base", "col", "embed", "source", "track", "wbr"}
# SVG's self-closed elements arrive as startendtag and need no balancing.


class Balance(HTMLParser):
    def __init__(self):
        super().__init__()
        self.stack = []
        self.fault = None

    def handle_starttag(self, tag, attrs):
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if self.fault:
            return
        if not self.stack or self.stack[-1] != tag:
            self.fault = "unbalanced </%s> at line %d (open: %s)" % (tag, self.getpos()[0], self.stack[-3:])
        else:
            self.stack.pop()


def main(path):
    text = open(path, encoding="utf-8").read()
    b = Balance()
    b.feed(text)
    b.close()
    if b.fault:
        sys.exit(b.fault)
    if b.stack:
        sys.exit("unclosed tags: %s" % b.stack)
    svgs = re.findall(r"<svg\b.*?</svg>", text, re.S)
    if not svgs:
        sys.exit("no <svg>")
    for s in svgs:
        dom = xml.dom.minidom.parseString(s)
        root = dom.documentElement
        name = root.getAttribute("data-plot")
        drawn = 0
        for el in root.getElementsByTagName("path") + root.getElementsByTagName("polyline"):
            d = el.getAttribute("d") or el.getAttribute("points")
            nums = re.findall(r"[-+0-9.eE]+|[A-Za-z]+", d)
            for n in nums:
                if n.isalpha() and n not in ("M", "L", "Z"):
                    sys.exit("plot %s: non-numeric coordinate %r" % (name, n))
                if not n.isalpha() and not math.isfinite(float(n)):
                    sys.exit("plot %s: non-finite coordinate %r" % (name, n))
            if sum(1 for n in nums if not n.isalpha()) >= 4:
                drawn += 1
        if drawn == 0:
            sys.exit("plot %s: nothing drawn" % name)
        print(name)


def png_colours(path):
    """Number of distinct colours of an 8-bit RGB/RGBA PNG (Chromium's
    screenshots), decoded here: zlib and the five row filters of PNG
    (ISO/IEC 15948, section 9)."""
    import struct
    import zlib
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit("%s: not a PNG" % path)
    pos, idat, w, h, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                sys.exit("%s: PNG depth %d colour type %d not handled" % (path, depth, ctype))
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 3 if ctype == 2 else 4
    raw, stride = zlib.decompress(idat), w * bpp
    prev, colours = bytearray(stride), set()
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        if y % 4 == 0:
            for x in range(0, w, 2):
                colours.add(bytes(line[x * bpp:x * bpp + 3]))
        prev = line
    print(len(colours))


if __name__ == "__main__":
    if sys.argv[1] == "--png":
        png_colours(sys.argv[2])
    else:
        main(sys.argv[1])
