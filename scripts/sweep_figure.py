#!/usr/bin/env python3
"""One figure of a sweep's report.html as a stand-alone SVG file (for docs).

  sweep_figure.py SWEEP_DIR/report.html FIGURE_ID OUT.svg

FIGURE_ID is the figure's id in the report (`heat-<column>` for a 2-D sweep's heat map, with
spaces as `_`, e.g. `heat-T-5_min.arrival_max_axis_sigma3_m`; `line-<group>` for a 1-D plot).
"""
import re
import sys


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    html = open(sys.argv[1], encoding="utf-8").read()
    m = re.search(r'<figure class="plot" id="' + re.escape(sys.argv[2]) + r'">(.*?)</figure>',
                  html, re.S)
    if not m:
        ids = re.findall(r'<figure class="plot" id="([^"]*)"', html)
        sys.exit(f"no figure {sys.argv[2]!r}; the report has: {', '.join(ids)}")
    svg = re.search(r"<svg.*?</svg>", m.group(1), re.S)
    if not svg:
        sys.exit(f"figure {sys.argv[2]!r} has no plot")
    text = svg.group(0)
    if "xmlns=" not in text[:200]:
        text = text.replace("<svg", '<svg xmlns="http://www.w3.org/2000/svg"', 1)
    open(sys.argv[3], "w", encoding="utf-8").write('<?xml version="1.0" encoding="utf-8"?>\n'
                                                   + text + "\n")
    print(f"wrote {sys.argv[3]} ({len(text)} bytes)")


if __name__ == "__main__":
    main()
