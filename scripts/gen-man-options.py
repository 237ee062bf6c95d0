#!/usr/bin/env python3
"""Write the OPTIONS section of the tools' man pages from their own option tables.

The model is ripgrep's: the prose of a page (DESCRIPTION, DETAILS, EXAMPLES, ...) is written by
hand in man/<tool>.1, and the list of options between the two marker comments below is made from
`tool --cdmp-options-json`, the table --help and the completions are made from, with each
option's value, choices, range, default and description. The pages are committed; cli.man
regenerates them into a scratch folder and fails when they differ from the committed ones
(`cmake --build <build> --target man-options` rewrites them in place).

Usage: gen-man-options.py --pages DIR --out DIR TOOL_PATH...
"""
import os
import re
import sys

from cdmp_options import arguments, load, names, summary, write

BEGIN = (".\\\" BEGIN OPTIONS: made by scripts/gen-man-options.py from"
         " `{tool} --cdmp-options-json`; edit the option table, not this list")
END = ".\\\" END OPTIONS"

# The options run_main gives every tool: listed after the tool's own.
COMMON = ("no-provenance", "version", "help")


# ---------------------------------------------------------------------------------------------
# mdoc text


def escape(text):
    """`text` safe as mdoc text or a macro argument: backslashes escaped, option names and
    negative numbers with a real minus sign (\\-), so that they can be copied."""
    text = text.replace("\\", "\\e")
    return re.sub(r"(?<![\w-])-(-?)(?=[\w])", lambda m: "\\-" + ("\\-" if m.group(1) else ""),
                  text)


def text_lines(text):
    """A description as mdoc text lines: one sentence a line (mandoc's style), first letter
    capitalized, ending with a period."""
    text = summary(text)
    if not text:
        return []
    text = text[0].upper() + text[1:]
    if not text.endswith("."):
        text += "."
    lines = []
    for sentence in re.split(r"(?<=\.) (?=[A-Z])", text):
        line = escape(sentence)
        if line.startswith((".", "'")):
            line = "\\&" + line
        lines.append(line)
    return lines


def range_text(check):
    """The words for a CLI11 validator description: "INT in [2 - 100000]", "POSITIVE", ..."""
    found = re.fullmatch(r"(INT|FLOAT) in \[(\S+) - (\S+)\]", check)
    if found:
        kind = "An integer" if found.group(1) == "INT" else "A number"
        return f"{kind} from {escape(found.group(2))} to {escape(found.group(3))}"
    return {"POSITIVE": "A positive number", "NONNEGATIVE": "A number >= 0"}.get(check)


# ---------------------------------------------------------------------------------------------
# one option


def head(option):
    """The .It line: every name of the option with its value (or its choices)."""
    if option["choices"]:
        value = " Cm " + " | ".join(escape(c) for c in option["choices"])
    elif option["value"] is not None:
        value = " Ar " + escape(option["value"])
    else:
        value = ""
    parts = ["Fl " + escape(name[1:]) + value for name in names(option)]
    return ".It " + " , ".join(parts)


def value_lines(option):
    """Range, repeatability, exclusions and default, as mdoc lines."""
    lines = []
    facts = [range_text(c) for c in option.get("checks", [])]
    facts = [f for f in facts if f]
    if option.get("repeatable") and "repeatable" not in option["description"].lower():
        facts.append("Repeatable" if not facts else "repeatable")
    default = option.get("default")
    if default and option["value"] is not None:
        if facts:
            lines.append("; ".join(facts) + "; default")
        else:
            lines.append("Default")
        macro = "Cm" if option["choices"] else "Li"
        lines.append(f".{macro} {escape(default)} .")
    elif facts:
        lines.append("; ".join(facts) + ".")
    for other in option.get("excludes", []):
        lines += ["Not with", f".Fl {escape(other[1:])} ."]
    return lines


def item(option):
    return [head(option)] + text_lines(option["description"]) + value_lines(option)


def option_list(options):
    if not options:
        return []
    out = [".Bl -tag -width Ds"]
    for option in options:
        out += item(option)
    return out + [".El"]


def ordered(options):
    """The tool's own options in the order of its table, then the ones every tool has."""
    own = [o for o in options if not set(o["long"]) & set(COMMON)]
    common = [o for o in options if set(o["long"]) & set(COMMON)]
    common.sort(key=lambda o: COMMON.index((set(o["long"]) & set(COMMON)).pop()))
    return own + common


# ---------------------------------------------------------------------------------------------
# one page


def with_subcommands(app):
    """Per subcommand its own options, then those all subcommands share (equal entries), then
    the options before the subcommand."""
    subs = app["subcommands"]
    shared = [o for o in subs[0]["options"] if all(o in s["options"] for s in subs[1:])]
    out = []
    for sub in subs:
        own = [o for o in sub["options"] if o not in shared]
        out += [f".Ss Options of Cm {escape(sub['name'])}"] + option_list(ordered(own))
    both = " and ".join(f"Cm {escape(s['name'])}" for s in subs)
    out += [f".Ss Options of {both}"] + option_list(ordered(shared))
    out += [".Ss Options before the subcommand"] + option_list(ordered(app["options"]))
    return out


def section(app):
    """The lines between the markers."""
    if app["subcommands"]:
        return with_subcommands(app)
    return option_list(ordered(app["options"]))


def rewrite(page, app):
    """`page` (the text of a man page) with its generated list made anew."""
    begin = BEGIN.format(tool=app["name"])
    lines = page.split("\n")
    starts = [i for i, line in enumerate(lines) if line.startswith(".\\\" BEGIN OPTIONS")]
    ends = [i for i, line in enumerate(lines) if line == END]
    if len(starts) != 1 or len(ends) != 1 or ends[0] < starts[0]:
        raise SystemExit(f"gen-man-options.py: the page of {app['name']} needs one pair of "
                         f"marker lines:\n{begin}\n{END}")
    return "\n".join(lines[:starts[0]] + [begin] + section(app) + lines[ends[0]:])


def main():
    args = arguments(__doc__, "folder for the rewritten pages",
                     pages_help="folder of the pages to read (man/)")
    for path in args.tools:
        app = load(path)
        name = app["name"] + ".1"
        with open(os.path.join(args.pages, name), encoding="utf-8") as f:
            page = f.read()
        write(args.out, name, rewrite(page, app))
    return 0


if __name__ == "__main__":
    sys.exit(main())
