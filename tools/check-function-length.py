#!/usr/bin/env python3
"""tools/check-function-length.py [--max N] [--all] [FILE...]

Checks the project rule "no function over 80 lines outside tests" (issue 11): lists every
function body in the given C/C++ files, or in every tracked *.c, *.h, *.cpp, *.hpp outside
tests/, that spans more than N lines (default 80) from its signature to its closing brace, and
exits 1 when there is one. --all prints every function's length instead (longest first).

A brace matcher, not a compiler: comments, string and character literals (raw strings too) and
preprocessor lines are blanked first, then each `{` at namespace or class scope is classified by
the text before it (a function when it has a balanced parameter list and no `=` outside it, a
namespace, class or enum otherwise). A lambda or a local class counts to the function it is in.
Macros that open or close braces unbalanced would mislead it; the tree has none.
"""
import argparse
import re
import subprocess
import sys
from pathlib import Path

SCOPE_WORDS = re.compile(r"\b(namespace|class|struct|union|extern)\b")
ENUM_WORD = re.compile(r"\benum\b")
ACCESS = re.compile(r"^\s*(public|private|protected)\s*:(?!:)")
# `) [const] [noexcept] [override] :` then a member name: a constructor's initializer list.
INIT_LIST = re.compile(r"\)\s*(?:const\s*)?(?:noexcept\s*)?:(?!:)")


def blank(text):
    """Comments, literals and preprocessor lines replaced by spaces, newlines kept."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#":
            # A preprocessor line, with its continuations.
            while i < n and not (text[i] == "\n" and text[i - 1] != "\\"):
                out.append("\n" if text[i] == "\n" else " ")
                i += 1
            continue
        if c == "\n":
            line_start = True
            out.append(c)
            i += 1
            continue
        if not c.isspace():
            line_start = False
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                out.append(" ")
                i += 1
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.extend("\n" if ch == "\n" else " " for ch in text[i:end])
            i = end
        elif c == "R" and text.startswith('"', i + 1) and not (i and (text[i - 1].isalnum() or text[i - 1] == "_")):
            delim_end = text.find("(", i + 2)
            delimiter = ")" + text[i + 2:delim_end] + '"'
            end = text.find(delimiter, delim_end)
            end = n if end < 0 else end + len(delimiter)
            out.extend("\n" if ch == "\n" else " " for ch in text[i:end])
            i = end
        elif c in "\"'":
            if c == "'" and i and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                out.append(" ")  # a digit separator: 1'000
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (min(j, n - 1) - i + 1))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def strip_template(head):
    """`template <...>` prefixes removed (their `=` defaults are not initializers)."""
    while True:
        m = re.match(r"\s*template\s*<", head)
        if not m:
            return head
        depth, j = 1, m.end()
        while j < len(head) and depth:
            depth += {"<": 1, ">": -1}.get(head[j], 0)
            j += 1
        head = head[j:]


def is_function_head(head):
    head = strip_template(head)
    if "(" not in head or head.count("(") != head.count(")"):
        return False
    depth = 0
    for k, ch in enumerate(head):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif ch == "=" and depth == 0:
            around = head[max(0, k - 9):k + 2]
            if "operator" not in around and head[k - 1] not in "=!<>" and head[k + 1:k + 2] != "=":
                return False
    return True


def functions(text):
    """(first line, last line, signature) of each function body in the text."""
    text = blank(text)
    found = []
    stack = []  # 'scope', 'function', 'other', 'init'
    head, head_line = "", None
    line = 1
    for ch in text:
        if ch == "\n":
            line += 1
        in_function = any(kind == "function" for kind, _ in stack)
        if in_function:
            if ch == "{":
                stack.append(("other", line))
            elif ch == "}":
                kind, start = stack.pop()
                if kind == "function":
                    found.append((start, line, signature))
            continue
        if ch == "{":
            accessless = ACCESS.sub("", head)
            if SCOPE_WORDS.search(strip_template(accessless)) and "(" not in accessless.split("{")[0]:
                stack.append(("scope", line))
            elif ENUM_WORD.search(accessless):
                stack.append(("other", line))
            elif accessless.count("(") > accessless.count(")") or (
                    INIT_LIST.search(accessless) and re.search(r"[\w>]\s*$", accessless)):
                # A default argument `= {}` or a member's brace initializer, not the body.
                stack.append(("init", line))
                head += "{"
                continue
            elif is_function_head(accessless):
                signature = " ".join(accessless.split())
                stack.append(("function", head_line or line))
            else:
                stack.append(("other", line))
            head, head_line = "", None
        elif ch == "}":
            kind, _ = stack.pop() if stack else ("scope", line)
            if kind == "init":
                head += "}"
                continue
            head, head_line = "", None
        elif ch == ";" and not stack_top_is(stack, "other"):
            head, head_line = "", None
        elif stack_top_is(stack, "other") or stack_top_is(stack, "init"):
            if stack_top_is(stack, "init"):
                head += ch
            continue
        else:
            if ACCESS.match(head + ch) and ch == ":":
                head, head_line = "", None
                continue
            if head_line is None and not ch.isspace():
                head_line = line
            head += ch
    return found


def stack_top_is(stack, kind):
    return bool(stack) and stack[-1][0] == kind


def tracked_sources(root):
    try:
        names = subprocess.run(["git", "ls-files", "*.c", "*.h", "*.cpp", "*.hpp"], cwd=root,
                               check=True, capture_output=True, text=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        names = [str(p.relative_to(root)) for ext in ("c", "h", "cpp", "hpp")
                 for p in root.rglob("*." + ext) if "build" not in p.parts]
    return sorted(n for n in names if not n.startswith("tests/"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max", type=int, default=80)
    parser.add_argument("--all", action="store_true")
    parser.add_argument("files", nargs="*")
    args = parser.parse_args()
    root = Path(__file__).resolve().parent.parent
    files = args.files or [str(root / f) for f in tracked_sources(root)]
    rows = []
    for name in files:
        try:
            text = Path(name).read_text(encoding="utf-8", errors="replace")
        except OSError as error:
            print(f"check-function-length: {name}: cannot read it: {error}", file=sys.stderr)
            return 2
        for first, last, signature in functions(text):
            rows.append((last - first + 1, name, first, signature))
    display = lambda n: str(Path(n).resolve().relative_to(root)) if Path(n).resolve().is_relative_to(root) else n
    if args.all:
        for length, name, first, signature in sorted(rows, reverse=True):
            print(f"{length:5d} {display(name)}:{first} {signature[:100]}")
        sys.stdout.flush()
        return 0
    long = sorted((r for r in rows if r[0] > args.max), reverse=True)
    for length, name, first, signature in long:
        print(f"{display(name)}:{first}: {length} lines (over {args.max}): {signature[:100]}")
    if long:
        print(f"check-function-length: {len(long)} of {len(rows)} functions over {args.max} lines")
        return 1
    print(f"check-function-length: {len(rows)} functions, none over {args.max} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
