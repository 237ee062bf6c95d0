"""Reading a tool's option table, shared by gen-completions.py and gen-man-options.py.

Each tool prints its configured CLI11 app as JSON with `--cdmp-options-json` (run_main in
tools/common/cli.hpp documents the shape): the same table --help is made from.
"""
import argparse
import json
import os
import subprocess


def load(tool_path):
    """The option table of the tool at `tool_path`, as a dict."""
    out = subprocess.run([tool_path, "--cdmp-options-json"], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def names(option):
    """The option's names as typed: ["-N", "--basis"]."""
    return ["-" + s for s in option["short"]] + ["--" + l for l in option["long"]]


def summary(text):
    """A description on one line."""
    return " ".join(text.split())


def arguments(doc, out_help, pages_help=None):
    """The command line both generators take: --out DIR (made if missing), the tools' paths, and
    for the man pages --pages DIR."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    if pages_help:
        parser.add_argument("--pages", required=True, help=pages_help)
    parser.add_argument("--out", required=True, help=out_help)
    parser.add_argument("tools", nargs="+", help="paths of the built tools")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    return args


def write(folder, name, text):
    with open(os.path.join(folder, name), "w", encoding="utf-8") as f:
        f.write(text)
