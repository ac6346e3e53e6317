#!/usr/bin/env python3
"""Medians of quiet.sh logs: env steps/s per label (the part after 'rN ')."""
import re, statistics, sys
from collections import defaultdict
rates = defaultdict(list)
label = None
for path in sys.argv[1:]:
    for line in open(path):
        m = re.match(r'== (\S+) r\d+ (.*?) \| idle', line)
        if m:
            label = f"{m.group(1)} {m.group(2)}"
            continue
        m = re.search(r'env steps/s\s+(\d+)', line)
        if m and label:
            rates[label].append(float(m.group(1)))
            label = None
for k, v in sorted(rates.items()):
    print(f"{k:45s} median {statistics.median(v):8.0f}  rounds {' '.join(f'{x:.0f}' for x in v)}")
