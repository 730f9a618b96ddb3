#!/usr/bin/python3
"""The documentation test can fail: check_docs.py on small documents made to break each rule
(a command that fails, a figure that differs at the printed precision, a command outside a
```sh block, a stale file block, a broken link) must report each at its line, and pass the
same documents made right. Runs without tvsim: the commands are shell built-ins."""

import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
HARNESS = os.path.join(HERE, "check_docs.py")

TABLE_SCRIPT = r'''printf '| case | error [rad] | status |\n|---|---|---|\n| a | 0.001714 | done |\n| b | 2.5e-05 +- 8.16e-05 | done |\n'
'''


def run(doc_text, *args):
    """Writes the document into a scratch copy of the harness's layout and runs it."""
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "tests", "docs"))
        os.makedirs(os.path.join(root, "docs"))
        with open(os.path.join(root, "tests", "docs", "check_docs.py"), "w") as f:
            with open(HARNESS) as h:
                f.write(h.read())
        with open(os.path.join(root, "docs", "t.md"), "w") as f:
            f.write(doc_text)
        with open(os.path.join(root, "docs", "table.sh"), "w") as f:
            f.write(TABLE_SCRIPT)
        with open(os.path.join(root, "docs", "shown.txt"), "w") as f:
            f.write("line one\nline two\n")
        r = subprocess.run([sys.executable, os.path.join(root, "tests", "docs", "check_docs.py"), "--tvsim", "/bin/true",
                            "docs/t.md", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        return r.returncode, r.stdout + r.stderr


def table(figure):
    return f'''<!-- doc-test: output t -->
```sh
bash docs/table.sh
```

<!-- doc-test: table t -->
| case | error [rad] | status |
|---|---|---|
| a | {figure} | done |
| b | 2.5e-05 +- 8.16e-05 | done |
'''


class Harness(unittest.TestCase):
    def test_a_document_that_holds_passes(self):
        rc, out = run("# t\n\n```sh\ntrue\nfalse   # exits 1\n```\n\n" + table("0.00171") +
                      "\n<!-- doc-test: file docs/shown.txt -->\n```text\nline one\nline two\n```\n[ok](table.sh)\n")
        self.assertEqual(rc, 0, out)
        self.assertIn("1 tables compared", out)

    def test_a_failing_command_fails_at_its_line(self):
        rc, out = run("# t\n\n```sh\ntrue\nfalse\ntrue\n```\n")
        self.assertEqual(rc, 1, out)
        self.assertIn("docs/t.md:5: `false` exited 1, the document shows 0", out)

    def test_a_wrong_exit_status_fails(self):
        rc, out = run("# t\n\n```sh\ntrue   # exits 2\n```\n")
        self.assertEqual(rc, 1, out)
        self.assertIn("exited 0, the document shows 2", out)

    def test_a_figure_that_differs_at_the_printed_precision_fails(self):
        rc, out = run(table("0.00172"))  # 0.001714 prints as 0.00171
        self.assertEqual(rc, 1, out)
        self.assertIn("column 'error [rad]': shown '0.00172', regenerated '0.001714'", out)
        rc, out = run(table("0.0017"))   # ... and as 0.0017 at two digits
        self.assertEqual(rc, 0, out)
        rc, out = run(table("0.00172"), "--labels-only")
        self.assertEqual(rc, 0, out)
        rc, out = run(table("0.00172").replace("| a |", "| c |"), "--labels-only")
        self.assertEqual(rc, 1, out)     # ... the labels still hold

    def test_a_shortened_run_compares_labels_only(self):
        doc = "<!-- doc-test: quick --fast -->\n```sh\ntrue\n```\n\n" + table("0.9")
        rc, out = run(doc)
        self.assertEqual(rc, 0, out)
        self.assertIn("labels only", out)
        rc, out = run(doc, "--full")
        self.assertEqual(rc, 1, out)

    def test_commands_outside_sh_blocks_fail(self):
        rc, out = run("# t\n\nRun it:\n\n    tvsim run scenes/x.xml\n\n```\n./scripts/demo.sh\n```\n")
        self.assertEqual(rc, 1, out)
        self.assertIn("docs/t.md:5: an indented command", out)
        self.assertIn("docs/t.md:8: a command in a ``` block", out)

    def test_a_stale_file_block_and_a_broken_link_fail(self):
        rc, out = run("<!-- doc-test: file docs/shown.txt -->\n```text\nline one\nline 2\n```\n\n[gone](nowhere.md)\n")
        self.assertEqual(rc, 1, out)
        self.assertIn("docs/t.md:4: the block differs from docs/shown.txt:2", out)
        self.assertIn("docs/t.md:7: link 'nowhere.md' does not resolve", out)

    def test_a_skip_needs_a_reason_and_is_reported(self):
        rc, out = run("<!-- doc-test: skip needs root; CI does it -->\n```sh\nfalse\n```\n")
        self.assertEqual(rc, 0, out)
        self.assertIn("skip docs/t.md:3: needs root; CI does it", out)


if __name__ == "__main__":
    unittest.main()
