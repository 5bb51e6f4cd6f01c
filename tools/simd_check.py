#!/usr/bin/env python3
"""Checks that every `#pragma omp simd` loop of the given C files is vectorised.

Compiles each file with the given compiler command and GCC's vectorisation report
(-fopt-info-vec-optimized), finds each `#pragma omp simd` (not `declare simd`) and the
loop under it (the pragma line to the loop's closing brace: GCC reports a scan loop at
its pragma), and passes a loop only if GCC reported "loop vectorized" inside it. Prints one line per loop (file:line, the function,
vectorised or NOT, with the vector size) and exits 1 if any loop was not vectorised.

usage: simd_check.py [--expect-fail] CC_COMMAND... -- FILE...
  CC_COMMAND: the compiler and its flags, e.g. gcc -std=c11 -O3 -march=x86-64 -fopenmp
  FILE: a C file, or UNIT=HEADER: compile UNIT, check the loops of HEADER (inlined there)
  --expect-fail: the check's own test: exit 0 only if some loop is NOT vectorised.
Standard library only (any python3)."""
import re
import subprocess
import sys
import tempfile
import os


def loops(path):
    """(pragma line, for line, end line, function) of each omp simd loop, 1-based."""
    src = open(path).read().split('\n')
    out = []
    func = '?'
    for i, line in enumerate(src):
        m = re.match(r'^(?:static\s+)?(?:inline\s+)?[\w\s\*]+?\b(\w+)\s*\(', line)
        if m and not line.startswith(' ') and not line.rstrip().endswith(';'):
            func = m.group(1)
        s = line.strip()
        if not s.startswith('#pragma omp') or ' simd' not in s or 'declare' in s:
            continue
        j = i + 1
        while j < len(src) and not src[j].strip().startswith('for'):
            j += 1
        if j == len(src):
            out.append((i + 1, None, None, func))
            continue
        depth, seen, k = 0, False, j
        while k < len(src):
            text = re.sub(r'"(\\.|[^"])*"', '', src[k])
            for ch in text:
                if ch == '{':
                    depth += 1
                    seen = True
                elif ch == '}':
                    depth -= 1
            if seen and depth <= 0:
                break
            if not seen and text.rstrip().endswith(';') and k > j:
                break
            k += 1
        out.append((i + 1, j + 1, k + 1, func))
    return out


def main(argv):
    expect_fail = False
    if argv and argv[0] == '--expect-fail':
        expect_fail = True
        argv = argv[1:]
    if '--' not in argv:
        print(__doc__)
        return 2
    cut = argv.index('--')
    cc, files = argv[:cut], argv[cut + 1:]
    bad = 0
    total = 0
    with tempfile.TemporaryDirectory() as tmp:
        for arg in files:
            unit, f = arg.split('=', 1) if '=' in arg else (arg, arg)
            obj = os.path.join(tmp, 'x.o')
            r = subprocess.run(cc + ['-fopt-info-vec-optimized', '-c', unit, '-o', obj],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            if r.returncode != 0:
                sys.stderr.write(r.stderr)
                print('simd_check: %s: does not compile' % unit)
                return 2
            done = {}
            base = os.path.basename(f)
            for line in r.stderr.split('\n'):
                m = re.match(r'^(.*?):(\d+):\d+: optimized: loop vectorized using (\d+) byte vectors', line)
                if m and os.path.basename(m.group(1)) == base:
                    done.setdefault(int(m.group(2)), []).append(int(m.group(3)))
            for pragma, first, last, func in loops(f):
                total += 1
                sizes = sorted({s for ln, v in done.items() if first and pragma <= ln <= last for s in v})
                if sizes:
                    print('simd_check: %s:%d (%s): vectorized, %s-byte vectors' %
                          (f, pragma, func, '/'.join(str(s) for s in sizes)))
                else:
                    print('simd_check: %s:%d (%s): NOT vectorized' % (f, pragma, func))
                    bad += 1
    print('simd_check: %d of %d omp simd loops vectorized (%s)' % (total - bad, total, ' '.join(cc)))
    if expect_fail:
        return 0 if bad else 1
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
