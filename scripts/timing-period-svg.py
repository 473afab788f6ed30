#!/usr/bin/env python3
"""Speed against period at the paper's duty cycle (t_cold : t_hot = 1 : 3) from the CSV of
`gelcrawl sweep scenarios/timing-period.sweep.toml`, one line per kinetics.thermal_lag, as an
SVG (standard library only; gelcrawl's own `plot` has no line plot of a column against a
zipped axis). Usage: scripts/timing-period-svg.py timing-period.csv docs/figures/timing-period.svg
"""
import csv
import math
import sys

rows = list(csv.DictReader(open(sys.argv[1])))
lines = {}
for r in rows:
    if not r["settled_speed_m_per_s"]:
        continue  # a point that did not settle has no settled speed: left out
    period = float(r["schedule.t_cold"].split()[0]) + float(r["schedule.t_hot"].split()[0])
    lines.setdefault(r["kinetics.thermal_lag"], []).append(
        (period / 60.0, float(r["settled_speed_m_per_s"]) * 6000.0)
    )
W, H, L, R, T, B = 900, 560, 90, 230, 50, 70
xs = [p for v in lines.values() for p, _ in v]
ys = [s for v in lines.values() for _, s in v]
x0, x1 = math.log10(min(xs)), math.log10(max(xs))
y0, y1 = 0.0, max(ys) * 1.08
X = lambda p: L + (math.log10(p) - x0) / (x1 - x0) * (W - L - R)
Y = lambda s: H - B - (s - y0) / (y1 - y0) * (H - T - B)
colors = ["#440154", "#21918c", "#e0a000", "#d62728"]
out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="DejaVu Sans, sans-serif">',
       f'<rect width="{W}" height="{H}" fill="white"/>',
       f'<text x="{L}" y="30" font-size="18" font-weight="bold">Settled speed against period at t_cold : t_hot = 1 : 3</text>']
for k in range(-1, 3):
    for m in (1, 2, 5):
        p = m * 10.0 ** k
        if min(xs) <= p <= max(xs):
            out.append(f'<line x1="{X(p):.1f}" y1="{H-B}" x2="{X(p):.1f}" y2="{T}" stroke="#ddd"/>')
            out.append(f'<text x="{X(p):.1f}" y="{H-B+20}" font-size="13" text-anchor="middle">{p:g}</text>')
for i in range(6):
    s = y0 + i * (y1 - y0) / 5
    out.append(f'<line x1="{L}" y1="{Y(s):.1f}" x2="{W-R}" y2="{Y(s):.1f}" stroke="#ddd"/>')
    out.append(f'<text x="{L-8}" y="{Y(s)+4:.1f}" font-size="13" text-anchor="end">{s:.3f}</text>')
out.append(f'<rect x="{L}" y="{T}" width="{W-L-R}" height="{H-T-B}" fill="none" stroke="black"/>')
out.append(f'<text x="{(L+W-R)/2}" y="{H-20}" font-size="15" text-anchor="middle">period [min] (log)</text>')
out.append(f'<text x="22" y="{(T+H-B)/2}" font-size="15" text-anchor="middle" transform="rotate(-90 22 {(T+H-B)/2})">settled speed [cm/min]</text>')
for i, (lag, pts) in enumerate(sorted(lines.items(), key=lambda kv: float(kv[0].split()[0]))):
    pts.sort()
    c = colors[i % len(colors)]
    path = " ".join(f"{X(p):.1f},{Y(s):.1f}" for p, s in pts)
    out.append(f'<polyline points="{path}" fill="none" stroke="{c}" stroke-width="2.5"/>')
    for p, s in pts:
        out.append(f'<circle cx="{X(p):.1f}" cy="{Y(s):.1f}" r="3" fill="{c}"/>')
    bp, bs = max(pts, key=lambda q: q[1])
    out.append(f'<circle cx="{X(bp):.1f}" cy="{Y(bs):.1f}" r="8" fill="none" stroke="{c}" stroke-width="2"/>')
    out.append(f'<line x1="{W-R+20}" y1="{T+20+i*50}" x2="{W-R+50}" y2="{T+20+i*50}" stroke="{c}" stroke-width="3"/>')
    out.append(f'<text x="{W-R+58}" y="{T+25+i*50}" font-size="14">thermal lag {lag}</text>')
    out.append(f'<text x="{W-R+58}" y="{T+43+i*50}" font-size="12">best {bs:.4f} at {bp*60:.0f} s</text>')
p = 8.0
out.append(f'<line x1="{X(p):.1f}" y1="{T}" x2="{X(p):.1f}" y2="{H-B}" stroke="black" stroke-dasharray="5,4"/>')
out.append(f'<text x="{X(p)-6:.1f}" y="{T+15}" font-size="12" text-anchor="end">paper: 2 min / 6 min</text>')
out.append("</svg>")
open(sys.argv[2], "w").write("\n".join(out) + "\n")
