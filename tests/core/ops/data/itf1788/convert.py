#!/usr/bin/env python3
"""Converts ITF1788 test files (.itl) into the plain vectors interval_itf1788_test.cpp reads.

Usage: convert.py [--origin TEXT] [--out-dir DIR] SUITE.itl...
  (to stdout, or one SUITE.txt per input in DIR; TEXT, where the .itl files came from, goes
  into each output's header line)

The files here were made from the ITF1788 suites (libieeep1788_elem, mpfi, fi_lib, c-xsc,
atan2; ITF1788 as kept at github.com/miguelraz/ITF1788, commit 0c6d781, directory itl/) by
  convert.py --origin "github.com/miguelraz/ITF1788 0c6d781" --out-dir . itl/*.itl

Only the operations surf4 has are kept, bare (undecorated) intervals only; everything else
(decorated tests, NaI, reverse and set operations, boolean and numeric functions) is skipped.
Each kept vector becomes one line

    <surf4 op> <testcase> <operands...> = <result>

where an interval is two C99 hex-float bounds (float.hex: exact, signs of zeros kept) or the
word `empty`, and powi's integer exponent is a decimal integer. A literal that is not a
binary64 number (decimal 0.1, say) denotes, as in IEEE 1788, the tightest interval around
it: its lower bound is rounded down and its upper bound up, exactly (Fraction arithmetic).
"""
import math
import os
import re
import sys
from fractions import Fraction

# ITL name -> (surf4 printed op name, operand kinds: 'i' interval, 'n' integer)
OPS = {
    "neg": ("neg", "i"), "add": ("add", "ii"), "sub": ("sub", "ii"), "mul": ("mul", "ii"),
    "div": ("div", "ii"), "sqr": ("square", "i"), "pown": ("powi", "in"), "pow": ("pow", "ii"),
    "sqrt": ("sqrt", "i"), "exp": ("exp", "i"), "log": ("log", "i"), "sin": ("sin", "i"),
    "cos": ("cos", "i"), "tan": ("tan", "i"), "sinh": ("sinh", "i"), "cosh": ("cosh", "i"),
    "tanh": ("tanh", "i"), "asin": ("asin", "i"), "acos": ("acos", "i"), "atan": ("atan", "i"),
    "atan2": ("atan2", "ii"), "abs": ("abs", "i"), "min": ("min", "ii"), "max": ("max", "ii"),
}

INF = float("inf")


def exact_value(tok):
    """The exact rational value of an ITL number literal, or +-inf."""
    t = tok.strip().lower()
    if t in ("infinity", "+infinity", "inf", "+inf"):
        return INF
    if t in ("-infinity", "-inf"):
        return -INF
    if t.startswith(("0x", "-0x", "+0x")):
        neg = t.startswith("-")
        body = t.lstrip("+-")[2:]
        mant, _, exp = body.partition("p")
        whole, _, frac = mant.partition(".")
        digits = (whole or "0") + frac
        value = Fraction(int(digits, 16), 16 ** len(frac)) * Fraction(2) ** int(exp or "0")
        return -value if neg else value
    return Fraction(t)


def is_neg_zero(tok):
    return tok.strip().startswith("-") and exact_value(tok) == 0


def bound(tok, down):
    """The binary64 bound for a literal: exact when representable, else rounded outward."""
    v = exact_value(tok)
    if isinstance(v, float):
        return v
    if v == 0:
        return -0.0 if is_neg_zero(tok) else 0.0
    try:
        f = float(v)  # correctly rounded (int / int true division)
    except OverflowError:
        f = INF if v > 0 else -INF
    if math.isinf(f) or Fraction(f) != v:
        if down and (math.isinf(f) or Fraction(f) > v):
            f = math.nextafter(f, -INF)
        elif not down and (math.isinf(f) or Fraction(f) < v):
            f = math.nextafter(f, INF)
    return f


def fmt(x):
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return float.hex(x)


def interval(text):
    """'[a, b]', '[a]', '[empty]', '[entire]' -> its output tokens, or None if not bare."""
    inner = text.strip()[1:-1].strip().lower()
    if inner == "empty":
        return "empty"
    if inner == "entire":
        return "-inf inf"
    parts = [p.strip() for p in inner.split(",")]
    if len(parts) == 1:
        parts = parts * 2
    lo, hi = bound(parts[0], True), bound(parts[1], False)
    return fmt(lo) + " " + fmt(hi)


TOKEN = re.compile(r"\[[^\]]*\](_[a-z]+)?|[^\s\[]+")


def convert(text, out):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    kept = 0
    for m in re.finditer(r"testcase\s+(\S+)\s*\{(.*?)\}", text, flags=re.S):
        case, body = m.group(1), m.group(2)
        for stmt in body.split(";"):
            stmt = " ".join(stmt.split())
            if "=" not in stmt:
                continue
            lhs, _, rhs = stmt.partition("=")
            toks = [t.group(0) for t in TOKEN.finditer(lhs)]
            if not toks or toks[0] not in OPS:
                continue
            name, kinds = OPS[toks[0]]
            args = toks[1:]
            res = [t.group(0) for t in TOKEN.finditer(rhs)]
            if len(args) != len(kinds) or not res:
                continue
            if any("_" in a or "nai" in a.lower() for a in args + res[:1]):
                continue  # decorated or NaI: not bare interval arithmetic
            fields = []
            ok = True
            for a, k in zip(args, kinds):
                if k == "n":
                    if not re.fullmatch(r"[-+]?\d+", a):
                        ok = False
                        break
                    fields.append(str(int(a)))
                else:
                    if not a.startswith("["):
                        ok = False
                        break
                    fields.append(interval(a))
            if not ok or not res[0].startswith("["):
                continue
            out.write(" ".join([name, case] + fields + ["=", interval(res[0])]) + "\n")
            kept += 1
    return kept


def main(argv):
    out_dir, origin = None, None
    while len(argv) >= 2 and argv[0] in ("--out-dir", "--origin"):
        if argv[0] == "--out-dir":
            out_dir = argv[1]
        else:
            origin = argv[1]
        argv = argv[2:]
    for path in argv:
        with open(path, encoding="utf-8") as f:
            text = f.read()
        suite = os.path.splitext(os.path.basename(path))[0]
        header = "# ITF1788 vectors from %s%s, converted by convert.py (see there for the format).\n" % (
            os.path.basename(path), " (" + origin + ")" if origin else "")
        if out_dir:
            with open(os.path.join(out_dir, suite + ".txt"), "w", encoding="utf-8") as out:
                out.write(header)
                n = convert(text, out)
        else:
            sys.stdout.write(header)
            n = convert(text, sys.stdout)
        sys.stderr.write("%s: %d vectors\n" % (suite, n))


if __name__ == "__main__":
    main(sys.argv[1:])
