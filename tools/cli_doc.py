#!/usr/bin/env python3
"""Refresh docs/cli.md's help blocks from the binary: each ```text block that begins with
`usage: armsim` is replaced by that command's --help (up to its model options, which
the page lists once), and the model options' block by theirs. `make test` checks that
the page and the binary agree (tests/test_cli.c); run this after changing a command.

Usage: tools/cli_doc.py [ARMSIM]
"""
import re
import subprocess
import sys

ARMSIM = sys.argv[1] if len(sys.argv) > 1 else "build/armsim"
DOC = "docs/cli.md"


def helptext(args):
    r = subprocess.run([ARMSIM] + args, capture_output=True, text=True)
    return (r.stdout or r.stderr).rstrip("\n")


def own_part(text):
    at = text.find("\nmodel options:\n")
    return text if at < 0 else text[:at]


def refresh(block):
    first = block.split("\n", 1)[0]
    if first.startswith("usage: armsim COMMAND"):
        return helptext(["--help"])
    m = re.match(r"usage: armsim (\w+)", first)
    if m:
        return own_part(helptext([m.group(1), "--help"]))
    if first == "model options:":
        t = helptext(["params", "--help"])
        return t[t.index("model options:"):].split("\n\n", 1)[0]
    return block


def main():
    text = open(DOC).read()
    out = re.sub(r"```text\n(.*?)\n```", lambda m: "```text\n" + refresh(m.group(1)) + "\n```", text, flags=re.S)
    if out != text:
        open(DOC, "w").write(out)
        print(f"{DOC}: refreshed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
