#!/usr/bin/env python3
"""Arithmetic mutation testing of the rule files (docs/testing.md).

cargo-mutants does not mutate method calls, and every rule is written with the `Real`
trait's methods (`.add`, `.sub`, `.mul`, `.div`, `.mul_ratio`, `.neg`, `.min`, `.max`). This
script rewrites one such call at a time in a copy of the tree, runs the rule tests (the same
set as scripts/mutants.sh, golden hashes excluded) and reports which rewrites no test
notices.

    scripts/arith_mutants.py [FILE ...]      default: the rule files of scripts/mutants.sh
    scripts/arith_mutants.py --list [FILE]   the mutants only
    scripts/arith_mutants.py --retest LIST   only the mutants named in LIST (e.g. a copy of
                                             an earlier arith.out/missed.txt)

Rewrites (each type-correct, so a compile error is rare and counted as unviable):
    a.add(b) -> a.sub(b)      a.sub(b) -> a.add(b)      a.mul(b) -> a.add(b)
    a.div(b) -> a.mul(b)      a.min(b) -> a.max(b)      a.max(b) -> a.min(b)
    a.neg()  -> a             a.mul_ratio(p, q) -> a.mul_ratio(q, p)  (or -> a if p == q)

Results in arith.out/: caught.txt, missed.txt, unviable.txt, timeout.txt (one mutant a line:
file:line:col: the rewrite), and the score on stdout. Uses the `mutants` profile.
"""

import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RULE_FILES = [
    "src/vortex/life.rs",
    "src/vortex/motion.rs",
    "src/field/rankine.rs",
    "src/particle/kernels.rs",
    "src/particle/death.rs",
    "src/particle/motion.rs",
    "src/particle/emission.rs",
    "src/fuel/heat.rs",
    "src/obstacle.rs",
]
RULE_TESTS = (
    "--lib --test equations --test rules --test emission --test obstacles --test fire "
    "--test eq14_exact --test stability --test passes --test numbers --test constants "
    "--test motion --test vector_kernels"
).split()
SWAP = {"add": "sub", "sub": "add", "mul": "add", "div": "mul", "min": "max", "max": "min"}
CALL = re.compile(r"\.(add|sub|mul|div|min|max|neg|mul_ratio)\(")
TIMEOUT = int(os.environ.get("ARITH_TIMEOUT", "180"))


def close_paren(text, open_at):
    """The index of the parenthesis that closes the one at `open_at`."""
    depth = 0
    for i in range(open_at, len(text)):
        if text[i] == "(":
            depth += 1
        elif text[i] == ")":
            depth -= 1
            if depth == 0:
                return i
    raise ValueError("unbalanced")


def split_args(s):
    """Top-level comma split of an argument list."""
    out, depth, start = [], 0, 0
    for i, c in enumerate(s):
        if c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        elif c == "," and depth == 0:
            out.append(s[start:i].strip())
            start = i + 1
    out.append(s[start:].strip())
    return [a for a in out if a]


def code_mask(text):
    """True for the characters outside comments, strings and `#[cfg(test)]` modules."""
    mask = [True] * len(text)
    for m in re.finditer(r"//[^\n]*|\"(?:\\.|[^\"\\])*\"", text):
        for i in range(m.start(), m.end()):
            mask[i] = False
    t = text.find("#[cfg(test)]")
    if t >= 0:
        for i in range(t, len(text)):
            mask[i] = False
    return mask


def mutants(path):
    """(offset, end, replacement, description) for every call site in the file."""
    text = open(os.path.join(ROOT, path)).read()
    mask = code_mask(text)
    found = []
    for m in CALL.finditer(text):
        if not mask[m.start()]:
            continue
        op = m.group(1)
        open_at = m.end() - 1
        close = close_paren(text, open_at)
        args = text[open_at + 1 : close]
        if op == "neg":
            if args.strip():
                continue
            found.append((m.start(), close + 1, "", ".neg() removed"))
        elif op == "mul_ratio":
            a = split_args(args)
            if len(a) != 2:
                continue
            if a[0] == a[1]:
                found.append((m.start(), close + 1, "", f".mul_ratio({args}) removed"))
            else:
                rep = f".mul_ratio({a[1]}, {a[0]})"
                found.append((m.start(), close + 1, rep, f".mul_ratio({a[0]}, {a[1]}) -> {rep}"))
        else:
            found.append((m.start(), m.end(), f".{SWAP[op]}(", f".{op}( -> .{SWAP[op]}("))
    line_of = lambda off: text.count("\n", 0, off) + 1
    col_of = lambda off: off - text.rfind("\n", 0, off)
    return text, [
        (s, e, r, f"{path}:{line_of(s)}:{col_of(s)}: {d}") for (s, e, r, d) in found
    ]


def copy_tree(lab):
    """The working tree into `lab` (its own target folder kept between runs)."""
    skip = {"target", "arith.out", "runs", ".git"}
    for name in os.listdir(lab) if os.path.isdir(lab) else []:
        if name != "target":
            p = os.path.join(lab, name)
            shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
    os.makedirs(lab, exist_ok=True)
    for name in os.listdir(ROOT):
        if name in skip or name.startswith("mutants.out"):
            continue
        src, dst = os.path.join(ROOT, name), os.path.join(lab, name)
        # Fresh modification times: the lab's target must not take a copied file for one
        # it has already built (the last mutant's build is newer than the original's).
        if os.path.isdir(src):
            shutil.copytree(src, dst, copy_function=shutil.copy)
        else:
            shutil.copy(src, dst)


def sh(cmd, cwd, timeout=None):
    return subprocess.run(
        cmd, cwd=cwd, timeout=timeout, stdout=subprocess.PIPE, stderr=subprocess.STDOUT
    )


def main():
    args = sys.argv[1:]
    listing = "--list" in args
    retest = None
    if "--retest" in args:
        i = args.index("--retest")
        retest = set(open(args[i + 1]).read().splitlines())
        del args[i : i + 2]
    files = [a for a in args if a != "--list"] or RULE_FILES
    all_mutants = [(f, *mutants(f)) for f in files]
    if retest is not None:
        all_mutants = [(f, t, [m for m in ms if m[3] in retest]) for f, t, ms in all_mutants]
    total = sum(len(m) for _, _, m in all_mutants)
    if listing:
        for _, _, ms in all_mutants:
            for m in ms:
                print(m[3])
        print(f"{total} mutants")
        return 0
    out = os.path.join(ROOT, "arith.out")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    # A copy of the tree, so the working tree is never left mutated.
    lab = os.path.join(os.environ.get("TMPDIR", "/tmp"), "kaen-arith-lab")
    copy_tree(lab)
    test = ["cargo", "test", "--profile", "mutants", *RULE_TESTS, "--", "--skip", "golden"]
    print(f"arith: baseline ({total} mutants to test)", flush=True)
    base = sh(test, lab)
    if base.returncode != 0:
        sys.stdout.write(base.stdout.decode(errors="replace")[-3000:])
        print("arith: the tests fail on the unmutated tree")
        return 1
    results = {"caught": [], "missed": [], "unviable": [], "timeout": []}
    n = 0
    for path, text, ms in all_mutants:
        target = os.path.join(lab, path)
        for start, end, rep, desc in ms:
            n += 1
            t0 = time.time()
            open(target, "w").write(text[:start] + rep + text[end:])
            try:
                build = sh(["cargo", "test", "--profile", "mutants", *RULE_TESTS, "--no-run"], lab)
                if build.returncode != 0:
                    kind = "unviable"
                else:
                    kind = "caught" if sh(test, lab, TIMEOUT).returncode != 0 else "missed"
            except subprocess.TimeoutExpired:
                kind = "timeout"
            finally:
                open(target, "w").write(text)
            results[kind].append(desc)
            with open(os.path.join(out, kind + ".txt"), "a") as f:
                f.write(desc + "\n")
            print(f"arith: {n}/{total} {kind:8} {desc} ({time.time() - t0:.0f} s)", flush=True)
    caught = len(results["caught"]) + len(results["timeout"])
    viable = caught + len(results["missed"])
    print(
        f"arith: {len(results['caught'])} caught, {len(results['timeout'])} timed out, "
        f"{len(results['missed'])} missed of {viable} viable ({len(results['unviable'])} unviable)"
    )
    if viable:
        print(f"arith: score {100 * caught // viable} % (caught or timed out)")
    for d in results["missed"]:
        print(f"  missed: {d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
