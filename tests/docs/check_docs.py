#!/usr/bin/python3
"""The documentation is a test: runs every command the docs show and regenerates every
results table they print.

    tests/docs/check_docs.py --tvsim build/tvsim [--build build] [--full] [--update]
                             [--list] [--keep DIR] [--exclude FILE.md]... [FILE.md ...]

The convention (docs/testing.md has it in full):

* A fenced block ```sh holds commands that are run, in order, in one bash per block, in
  a workspace of their own per document (a temporary directory holding the repository's
  scenes/, assets/, examples/, scripts/ and tests/ as links, build/tvsim the binary under
  test, and `tvsim` on PATH). A command must exit 0 unless its trailing comment says
  otherwise: `tvsim check bad.xml   # exits 2`.
* Commands that are not run (usage lines, commands for another machine) are written in a
  ```text block. A line outside ```sh blocks that starts like a command (`tvsim `,
  `./scripts/`, `cmake `, ...) is an error, so nothing that looks runnable escapes.
* An HTML comment just before a block or a table gives directives, separated by `;`:
    <!-- doc-test: skip REASON -->         the block is not run (the reason, the rest of the
                                           comment, is printed)
    <!-- doc-test: output NAME -->         the block's standard output is kept as NAME
    <!-- doc-test: quick ARGS -->          a slow block: by default each command runs with
                                           ARGS appended (e.g. --set physics.duration=10);
                                           --full runs it as written
    <!-- doc-test: table NAME [N] -->      the markdown table that follows is the N-th
                                           (default 1st) table printed in output NAME
  A table is compared cell by cell: text must be equal, and each number must equal the
  regenerated one rounded to the digits the document prints. A table printed by a block that
  ran shortened (quick), or after one in the same document, is compared by its text cells
  only (rows, labels, status).
* Relative links [text](path) must resolve, in the source tree and (with --build) in an
  installed tree (`cmake --install` to a temporary prefix), where README.md and docs/ live
  under share/doc/tvsim.

--full runs the slow blocks as written and compares every table; --update rewrites the
documents' tables with the regenerated ones (use with --full). Exit status 0 when
everything holds, 1 otherwise (each failure names the document and line).
"""

import argparse
import decimal
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
DEFAULT_DOCS = ["README.md", "docs/*.md", "scenes/README.md", "scenes/sweeps/README.md", "examples/README.md"]
# What a line that starts like a command starts with (outside ```sh blocks: an error).
COMMAND_START = re.compile(r"^(\$ )?(tvsim |\./scripts/|scripts/|build/|cmake |ctest |cpack |sudo |python3 |"
                           r"valgrind |callgrind_annotate |h5dump |cp -r |cd |\(cd )")
EXIT_COMMENT = re.compile(r"#.*\bexits? (\d+)\b")
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def installed_doc(doc):
    """Whether an installed tvsim holds this document (every one the harness reads does)."""
    return doc == "README.md" or doc.startswith(("docs/", "scenes/", "examples/"))


WORKSPACE_LINKS = ["scenes", "assets", "examples", "scripts", "tests", "docs", "cmake", "README.md"]


class Block:
    def __init__(self, doc, line, lang, lines, directives):
        self.doc, self.line, self.lang, self.lines, self.directives = doc, line, lang, lines, directives

    def where(self, offset=0):
        return f"{self.doc}:{self.line + offset}"


class Table:
    def __init__(self, doc, line, rows, directives):
        self.doc, self.line, self.rows, self.directives = doc, line, rows, directives


def parse_directives(text):
    out = {}
    head, sep, tail = text.partition("skip")
    if sep and not head.strip(" ;"):  # "skip REASON": the reason is the rest, ';' and all
        return {"skip": tail.strip()}
    if sep and head.rstrip().endswith(";"):
        out["skip"] = tail.strip()
        text = head
    for part in text.split(";"):
        part = part.strip()
        if not part:
            continue
        key, _, value = part.partition(" ")
        if key not in ("skip", "output", "quick", "table", "file"):
            raise ValueError(f"unknown doc-test directive '{key}'")
        out[key] = value.strip()
    return out


def table_rows(lines):
    rows = []
    for l in lines:
        cells = [c.strip() for c in l.strip().strip("|").split("|")]
        if all(re.fullmatch(r":?-{3,}:?", c) for c in cells):
            continue
        rows.append(cells)
    return rows


def parse_markdown(doc, text):
    """Blocks, tables and the errors of the convention, in document order."""
    blocks, tables, errors, files = [], [], [], []
    lines = text.split("\n")
    pending = None  # directives waiting for their block or table
    pending_line = 0
    i = 0
    while i < len(lines):
        l = lines[i]
        m = re.match(r"^\s*<!--\s*doc-test:(.*?)-->\s*$", l)
        if m:
            try:
                pending = parse_directives(m.group(1))
                pending_line = i + 1
            except ValueError as e:
                errors.append(f"{doc}:{i + 1}: {e}")
            i += 1
            continue
        f = re.match(r"^(\s*)```\s*([\w+-]*)", l)
        if f:
            lang = f.group(2)
            body = []
            j = i + 1
            while j < len(lines) and not re.match(r"^\s*```\s*$", lines[j]):
                body.append(lines[j])
                j += 1
            if j == len(lines):
                errors.append(f"{doc}:{i + 1}: a code block that is never closed")
            block = Block(doc, i + 2, lang, body, pending or {})
            if lang == "sh":
                blocks.append(block)
            else:
                if pending and "file" in pending and len(pending) == 1:
                    files.append(block)
                elif pending:
                    errors.append(f"{doc}:{pending_line}: doc-test directives other than 'file' before a ```{lang} "
                                  "block (only ```sh blocks run)")
                if lang not in ("text",):
                    for k, b in enumerate(body):
                        if COMMAND_START.match(b.strip()) and lang in ("", "console", "bash", "shell"):
                            errors.append(f"{doc}:{i + 2 + k}: a command in a ```{lang or ''} block: write it in a "
                                          "```sh block (run by the doc test) or a ```text block (not run)")
            pending = None
            i = j + 1
            continue
        if l.lstrip().startswith("|") and i + 1 < len(lines) and re.match(r"^\s*\|(\s*:?-{3,}:?\s*\|)+\s*$",
                                                                              lines[i + 1]):
            j = i
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                j += 1
            tables.append(Table(doc, i + 1, table_rows(lines[i:j]), pending or {}))
            if pending and "table" not in pending:
                errors.append(f"{doc}:{pending_line}: directives before a table need 'table NAME'")
            pending = None
            i = j
            continue
        if l.startswith("    ") and COMMAND_START.match(l.strip()):
            errors.append(f"{doc}:{i + 1}: an indented command: write it in a ```sh block (run by the doc test) or a "
                          "```text block (not run)")
        if l.strip() and pending:
            errors.append(f"{doc}:{pending_line}: a doc-test directive must stand just before its block or table")
            pending = None
        i += 1
    return blocks, tables, errors, files


def check_file_blocks(files):
    """Each block marked `file PATH` must be the whole of that file."""
    errors = []
    for b in files:
        path = os.path.join(SOURCE, b.directives["file"])
        if not os.path.isfile(path):
            errors.append(f"{b.where()}: the block shows '{b.directives['file']}', which does not exist")
            continue
        shown = "\n".join(b.lines).strip("\n")
        actual = open(path).read().strip("\n")
        if shown != actual:
            for k, (x, y) in enumerate(zip(shown.split("\n") + [""] * 9999, actual.split("\n"))):
                if x != y:
                    errors.append(f"{b.where(k)}: the block differs from {b.directives['file']}:{k + 1}: shown "
                                  f"'{x.strip()}', the file has '{y.strip()}'")
                    break
            else:
                errors.append(f"{b.where()}: the block is longer than {b.directives['file']}")
    return errors


def commands(block):
    """(offset in the block, command text) for each logical command (\\ continues a line)."""
    out, cur, start = [], "", 0
    for k, l in enumerate(block.lines):
        s = l.rstrip()
        if not cur:
            start = k
            if not s.strip() or s.strip().startswith("#"):
                continue
        if s.endswith("\\"):
            cur += s[:-1] + " "
            continue
        cur += s
        out.append((start, cur.strip()))
        cur = ""
    if cur:
        out.append((start, cur.strip()))
    return out


def split_comment(cmd):
    """The command and its trailing comment (a # outside quotes, after a space)."""
    quote = None
    for k, ch in enumerate(cmd):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (k == 0 or cmd[k - 1] in " \t"):
            return cmd[:k].rstrip(), cmd[k:]
    return cmd, ""


def script_for(block, quick_args):
    """A bash script running each command of the block and reporting its status."""
    parts = ["set -o pipefail", "__dt_status() { echo \"$1 $2\" >> \"$__DOCTEST_STATUS\"; }"]
    for offset, cmd in commands(block):
        body, comment = split_comment(cmd)
        m = EXIT_COMMENT.search(comment)
        want = int(m.group(1)) if m else 0
        if quick_args:
            body = body + " " + quick_args
        parts.append(f"{body}\n__rc=$?; __dt_status {offset} $__rc; [ $__rc -eq {want} ] || exit 97")
    return "\n".join(parts) + "\n"


def make_workspace(root, tvsim):
    os.makedirs(os.path.join(root, "build"), exist_ok=True)
    os.makedirs(os.path.join(root, "bin"), exist_ok=True)
    for name in WORKSPACE_LINKS:
        src = os.path.join(SOURCE, name)
        if os.path.exists(src):
            os.symlink(src, os.path.join(root, name))
    for d in ("build", "bin"):
        os.symlink(tvsim, os.path.join(root, d, "tvsim"))


def run_block(block, ws, env, quick, log):
    quick_args = block.directives.get("quick", "") if quick else ""
    script = script_for(block, quick_args)
    status_file = os.path.join(ws, ".doctest_status")
    open(status_file, "w").close()
    env = dict(env, __DOCTEST_STATUS=status_file)
    t0 = time.time()
    p = subprocess.run(["bash", "-c", script], cwd=ws, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = p.stdout, p.stderr
    statuses = open(status_file).read()
    dt = time.time() - t0
    done = {}
    for l in statuses.splitlines():
        off, rc = l.split()
        done[int(off)] = int(rc)
    failures = []
    for offset, cmd in commands(block):
        body, comment = split_comment(cmd)
        m = EXIT_COMMENT.search(comment)
        want = int(m.group(1)) if m else 0
        rc = done.get(offset)
        if rc is None:
            if not failures:
                failures.append(f"{block.where(offset)}: not run (an earlier command of the block failed): {body}")
            break
        if rc != want:
            tail = "\n".join(err.decode(errors="replace").strip().splitlines()[-12:])
            failures.append(f"{block.where(offset)}: `{body}{(' ' + quick_args) if quick_args else ''}` exited {rc}, "
                            f"the document shows {want}\n    stderr: " + tail.replace("\n", "\n    "))
            break
    log(f"  {'FAIL' if failures else 'ok  '} {block.where()} ({dt:.1f} s){' quick' if quick_args else ''}: "
        f"{commands(block)[0][1][:90] if commands(block) else '(empty)'}")
    return out.decode(errors="replace"), failures, dt, bool(quick_args)


def markdown_tables(text):
    """Every markdown table in a text, as lists of rows of cells."""
    lines = text.split("\n")
    out, i = [], 0
    while i < len(lines):
        if lines[i].lstrip().startswith("|") and i + 1 < len(lines) and re.match(
                r"^\s*\|(\s*:?-{3,}:?\s*\|)+\s*$", lines[i + 1]):
            j = i
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                j += 1
            out.append((lines[i:j], table_rows(lines[i:j])))
            i = j
        else:
            i += 1
    return out


def same_number(shown, regen):
    """Whether the regenerated number, rounded to the digits `shown` prints, is `shown`."""
    if shown == regen:
        return True
    try:
        d, r = decimal.Decimal(shown), decimal.Decimal(regen)
    except decimal.InvalidOperation:
        return False
    exp = d.as_tuple().exponent
    return r.quantize(decimal.Decimal(1).scaleb(exp), rounding=decimal.ROUND_HALF_EVEN) == d


def compare_cell(shown, regen, numbers):
    ts, tr = NUMBER.split(shown), NUMBER.split(regen)
    ns, nr = NUMBER.findall(shown), NUMBER.findall(regen)
    if ts != tr or len(ns) != len(nr):
        return False
    return not numbers or all(same_number(a, b) for a, b in zip(ns, nr))


def compare_table(table, regen_rows, numbers):
    diffs = []
    if len(table.rows) != len(regen_rows):
        diffs.append(f"{len(table.rows) - 1} rows shown, {len(regen_rows) - 1} regenerated")
    for k, (a, b) in enumerate(zip(table.rows, regen_rows)):
        if len(a) != len(b):
            diffs.append(f"row {k}: {len(a)} cells shown, {len(b)} regenerated")
            continue
        for c, (x, y) in enumerate(zip(a, b)):
            if not compare_cell(x, y, numbers):
                head = table.rows[0][c] if c < len(table.rows[0]) else c
                diffs.append(f"line {table.line + k + (1 if k else 0)}, column '{head}': shown '{x}', "
                             f"regenerated '{y}'")
    return diffs


def check_links(doc, text, base_dir, installed_paths=(), prefix=None):
    errors = []
    for p in installed_paths:
        if not os.path.exists(p):
            errors.append(f"{doc}: not installed as {os.path.relpath(p, prefix)}")
    installed_paths = [p for p in installed_paths if os.path.exists(p)]
    for n, l in enumerate(text.split("\n"), 1):
        for target in LINK.findall(re.sub(r"`+[^`]*`+", "", l)):  # not inside `code`
            if re.match(r"^[a-z]+:", target) or target.startswith("#"):
                continue
            path = target.split("#")[0]
            if not os.path.exists(os.path.normpath(os.path.join(base_dir, path))):
                errors.append(f"{doc}:{n}: link '{target}' does not resolve in the source tree")
            for inst in installed_paths:
                if not os.path.exists(os.path.normpath(os.path.join(os.path.dirname(inst), path))):
                    errors.append(f"{doc}:{n}: link '{target}' does not resolve in the installed "
                                  f"{os.path.relpath(inst, prefix)}")
    return errors


def install_tree(build, prefix, log):
    t0 = time.time()
    r = subprocess.run(["cmake", "--install", build, "--prefix", prefix], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE)
    if r.returncode != 0:
        raise RuntimeError("cmake --install failed: " + r.stderr.decode(errors="replace"))
    installed = {}
    for root, _, files in os.walk(prefix):
        for f in files:
            full = os.path.join(root, f)
            installed.setdefault(f, []).append(full)
    log(f"installed to {prefix} ({time.time() - t0:.1f} s)")
    return installed


def installed_copies(doc, prefix):
    """Where a document lands in an installed tree (cmake/tvsim_install.cmake): share/tvsim
    mirrors the repository's README.md, docs/, scenes/ and examples/; share/doc/tvsim holds
    README.md with links to those."""
    rel = {"README.md": ["share/doc/tvsim/README.md", "share/tvsim/README.md"]}.get(doc, ["share/tvsim/" + doc])
    return [os.path.join(prefix, r) for r in rel]


def update_table(path, table, regen_lines):
    lines = open(path).read().split("\n")
    start = table.line - 1
    end = start
    while end < len(lines) and lines[end].lstrip().startswith("|"):
        end += 1
    lines[start:end] = regen_lines
    open(path, "w").write("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("docs", nargs="*", help="documents, relative to the repository (default: all)")
    ap.add_argument("--tvsim", required=False, help="the tvsim binary under test (default build/tvsim)")
    ap.add_argument("--build", help="the build tree: also check the links of an installed tree")
    ap.add_argument("--full", action="store_true", help="run slow blocks as written, compare every table")
    ap.add_argument("--update", action="store_true", help="rewrite the documents' tables with the regenerated ones")
    ap.add_argument("--list", action="store_true", help="list blocks and tables, run nothing")
    ap.add_argument("--keep", help="keep the workspaces under this directory")
    ap.add_argument("--exclude", action="append", default=[], help="a document not to read (repeatable)")
    ap.add_argument("--labels-only", action="store_true",
                    help="compare tables by their text only (a build whose figures are not the documented ones)")
    a = ap.parse_args()

    import glob
    docs = []
    for pattern in a.docs or DEFAULT_DOCS:
        for f in sorted(glob.glob(os.path.join(SOURCE, pattern))):
            rel = os.path.relpath(f, SOURCE)
            if rel not in docs and rel not in a.exclude:
                docs.append(rel)
    tvsim = os.path.abspath(a.tvsim or os.path.join(SOURCE, "build", "tvsim"))
    if not a.list and not os.access(tvsim, os.X_OK):
        print(f"check_docs: no tvsim binary at {tvsim} (--tvsim)", file=sys.stderr)
        return 2

    def log(s):
        print(s, flush=True)

    t_start = time.time()
    failures, skipped, timings = [], [], []
    top = a.keep or tempfile.mkdtemp(prefix="tvsim-docs.")
    os.makedirs(top, exist_ok=True)
    prefix = None
    if a.build and not a.list:
        prefix = os.path.join(top, "prefix")
        try:
            install_tree(a.build, prefix, log)
        except RuntimeError as e:
            failures.append(str(e))
            prefix = None
    tables_checked = 0
    try:
        for doc in docs:
            text = open(os.path.join(SOURCE, doc)).read()
            blocks, tables, errors, files = parse_markdown(doc, text)
            failures += errors + check_file_blocks(files)
            failures += check_links(doc, text, os.path.dirname(os.path.join(SOURCE, doc)),
                                    installed_copies(doc, prefix) if prefix and installed_doc(doc) else (),
                                    prefix)
            if a.list:
                for b in blocks:
                    mode = "skip" if "skip" in b.directives else ("quick" if "quick" in b.directives else "run")
                    for off, c in commands(b):
                        log(f"{b.where(off)}: [{mode}] {c}")
                for t in tables:
                    if "table" in t.directives:
                        log(f"{t.doc}:{t.line}: [table] from {t.directives['table']}")
                continue
            if not blocks and not any("table" in t.directives for t in tables):
                continue
            log(f"{doc}:")
            ws = os.path.join(top, doc.replace("/", "_").replace(".md", ""))
            os.makedirs(ws, exist_ok=True)
            make_workspace(ws, tvsim)
            env = dict(os.environ)
            env["PATH"] = os.path.join(ws, "bin") + os.pathsep + env.get("PATH", "")
            env["TVSIM_BIN"] = os.path.join(ws, "build", "tvsim")
            env.pop("TVSIM_DATA_DIR", None)
            outputs = {}
            shortened = False
            for b in blocks:
                if "skip" in b.directives:
                    if not b.directives["skip"]:
                        failures.append(f"{b.where()}: 'skip' needs a reason")
                    skipped.append(f"{b.where()}: {b.directives['skip']}")
                    log(f"  skip {b.where()}: {b.directives['skip']}")
                    continue
                out, fails, dt, quick_run = run_block(b, ws, env, not a.full, log)
                # Whatever runs after a shortened block may read what it wrote.
                shortened = shortened or quick_run
                timings.append((dt, b.where()))
                failures += fails
                if "output" in b.directives:
                    outputs[b.directives["output"]] = (out, shortened, b)
            for t in tables:
                if "table" not in t.directives:
                    continue
                name, _, nth = t.directives["table"].partition(" ")
                if name not in outputs:
                    failures.append(f"{t.doc}:{t.line}: table from output '{name}', which no block of {doc} gave")
                    continue
                out, shortened, b = outputs[name]
                found = markdown_tables(out)
                k = int(nth or 1)
                if len(found) < k:
                    failures.append(f"{t.doc}:{t.line}: output '{name}' ({b.where()}) printed {len(found)} tables, "
                                    f"not {k}")
                    continue
                regen_lines, regen_rows = found[k - 1]
                numbers = not shortened and not a.labels_only
                diffs = compare_table(t, regen_rows, numbers=numbers)
                tables_checked += 1
                how = "every figure" if numbers else ("labels only: shortened run" if shortened else "labels only")
                log(f"  {'FAIL' if diffs else 'ok  '} table {t.doc}:{t.line} ({how})")
                if diffs and a.update and numbers:
                    update_table(os.path.join(SOURCE, doc), t, regen_lines)
                    log(f"       updated {t.doc}:{t.line}")
                elif diffs:
                    failures.append(f"{t.doc}:{t.line}: the table differs from what `{commands(b)[0][1]}` "
                                    f"({b.where()}) prints:\n    " + "\n    ".join(diffs[:20]))
    finally:
        if not a.keep:
            shutil.rmtree(top, ignore_errors=True)
    if a.list:
        for f in failures:
            print(f, file=sys.stderr)
        return 1 if failures else 0
    total = time.time() - t_start
    log(f"\n{len(timings)} blocks run, {len(skipped)} skipped, {tables_checked} tables compared, {total:.1f} s "
        f"({'full' if a.full else 'quick: slow blocks shortened'})")
    for dt, w in sorted(timings, reverse=True)[:5]:
        log(f"  {dt:6.1f} s  {w}")
    if failures:
        print(f"\n{len(failures)} failures:", file=sys.stderr)
        for f in failures:
            print(f, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
