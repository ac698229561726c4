#!/usr/bin/env python3
"""Count a learning agent's refused strokes by reason, and when they fall relative to the hit.

    scripts/agent_refusals.py OUT/seed-1/log.ttlog [more logs...]

Reads each log.ttlog (engine/recorder.h framing), decodes the trial records with `protoc
--decode` (no Python protobuf needed), and prints per group (the demonstration phase
"demonstrate" = teacher, every other phase = agent) the trials, racket hits (metric
<name>.hit), strokes braked after the hit (<name>.finished_at_rest) and refusals, then every
refusal reason (numbers replaced by #) with its time class from the " at T s from the hit"
suffix: before (T <= 0), 0-20ms, after (T > 20 ms), or ? (no time: the plan itself failed, or
a joint fault of planStroke without finish_at_rest, which carries no time).
"""
import collections
import os
import re
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def varint(b, i):
    r = s = 0
    while True:
        c = b[i]
        i += 1
        r |= (c & 0x7F) << s
        s += 7
        if c < 0x80:
            return r, i


def encode_varint(n):
    out = bytearray()
    while True:
        c = n & 0x7F
        n >>= 7
        if n:
            out.append(c | 0x80)
        else:
            out.append(c)
            return bytes(out)


def trials(path, tmp):
    """Per trial record: phase, executed, refused, and its metrics."""
    b = open(path, 'rb').read()
    i = 8  # the magic
    wrapped = bytearray()
    while i < len(b):
        if struct.unpack('<I', b[i:i + 4])[0] != 0x52435454:
            raise SystemExit(f'{path}: bad record marker at byte {i}')
        n, i = varint(b, i + 4)
        wrapped += b'\x0a' + encode_varint(n) + b[i:i + n]
        i += n + 4  # payload, CRC
    txt = subprocess.run(
        ['protoc', '--decode=All', '-I' + tmp, '-I' + os.path.join(ROOT, 'engine/proto'),
         'all.proto'], input=bytes(wrapped), capture_output=True, check=True).stdout.decode()
    out = []
    for blk in txt.split('\nr {')[1:]:
        if 'trial {' not in blk:
            continue
        phase = re.search(r'phase: "([^"]*)"', blk)
        refused = re.search(r'refused: "((?:[^"\\]|\\.)*)"', blk)
        metrics = {m.group(1): float(m.group(2))
                   for m in re.finditer(r'name: "([^"]+)"\s*value: ([-0-9.e+]+|inf|nan)', blk)}
        out.append(dict(phase=phase.group(1) if phase else '', executed='executed: true' in blk,
                        refused=refused.group(1) if refused else '', metrics=metrics))
    return out


def classify(reason):
    m = re.search(r' at (-?[0-9.]+) s from the hit', reason)
    if not m:
        when = '?'
    else:
        t = float(m.group(1))
        when = 'before' if t <= 0 else ('0-20ms' if t <= 0.02 else 'after')
    key = re.sub(r' at -?[0-9.]+ s from the hit.*', '', reason)
    return when, re.sub(r'-?[0-9]+\.[0-9]+', '#', key)


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    with tempfile.TemporaryDirectory() as tmp:
        with open(os.path.join(tmp, 'all.proto'), 'w') as f:
            f.write('syntax = "proto2";\nimport "log.proto";\n'
                    'message All { repeated ttsim.proto.LogRecord r = 1; }\n')
        count, hits, braked = (collections.Counter() for _ in range(3))
        reasons = collections.Counter()
        for path in sys.argv[1:]:
            for t in trials(path, tmp):
                g = 'teacher' if t['phase'] == 'demonstrate' else 'agent'
                count[g] += 1
                hits[g] += sum(v for k, v in t['metrics'].items() if k.endswith('.hit'))
                braked[g] += sum(v for k, v in t['metrics'].items()
                                 if k.endswith('.finished_at_rest'))
                if not t['executed']:
                    reasons[(g,) + classify(t['refused'])] += 1
    for g in count:
        refused = sum(v for k, v in reasons.items() if k[0] == g)
        print(f'{g}: {count[g]} trials, {hits[g]:.0f} hits, {braked[g]:.0f} braked after the hit, '
              f'{refused} refused')
        for (gg, when, why), v in sorted(reasons.items(), key=lambda x: -x[1]):
            if gg == g:
                print(f'  {v:6d}  {when:7s} {why}')


if __name__ == '__main__':
    main()
