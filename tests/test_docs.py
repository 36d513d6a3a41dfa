"""Every example in README.md and docs/*.md runs as shown and prints what it quotes.

The convention (also stated in docs/development.md):

* A fenced block whose info string is ``console`` is a shell session.  A line
  starting with ``$ `` is a command (a line ending in `` \\`` continues on the
  next line); the lines after it, up to the next ``$ `` line or the end of the
  block, are its expected standard output.  A line ``...`` stands for any
  number of omitted lines (none included).  A command with no lines after it
  is run, but its output is not compared.
* Each command runs with ``bash -c`` and must exit 0, unless it ends in a shell
  comment ``# exit N``: then it must exit N.  A pipeline's status is that of its
  last command, as in a reader's shell; a command whose status needs the shell's
  ``pipefail`` says so, ``# exit N (with pipefail)``, and only then runs under it.
  A failing command can also show its status:
  ``$ roorient adjust nothing.csv; echo "exit code $?"``.
  Standard error is not compared; show it with ``2>&1``.
* The commands of one block run in order in a fresh temporary folder holding
  copies of ``samples/``, ``scripts/`` and ``docs/`` (so ``-o`` never touches
  the checkout), with this interpreter's ``bin`` first on PATH, no
  ``ROORIENT_*`` variables and an empty user config.
* A quoted line matches an output line when the two are equal, whitespace and
  table rules (``━``, ``─``) included (trailing spaces aside: an editor strips them),
  with every number compared as a value: the words, ids, signs and exit codes
  exactly, the numbers within a relative 1e-9 (``RTOL``).  Whitespace is exact
  wherever the two numbers around it are spelled alike.  Where a quoted and a
  printed number agree as values but are spelled with other widths (0.1 and
  0.10000000000000001), the runs of spaces between that number and its neighbours
  may differ, by no more than the difference of the widths, and only in length:
  a table column padded for the wider spelling still matches, a misaligned one
  (``a │ 1.5`` quoted for ``a     │ 1.5``) does not.  The tables round their
  numbers to a few digits, so their widths do not change across machines; the
  long spellings are in CSV and JSON, which have no padding.  The last digits of a
  17-digit number depend on the processor's floating-point kernels (an AMD
  EPYC prints 26.562759988305668 where the Xeon that made the page printed
  26.562759988305697), so no page's spelling of a float is compared across
  machines.  A block whose numbers come from numerical differentiation may
  widen the tolerance, and must name why, on the line just before its fence:
  ``<!-- docs-test: rtol=1e-6 (the strip's Jacobian is a central difference) -->``.
* The ``pycon`` blocks (``>>> `` lines) of a page are one Python session, run
  in order by doctest in such a folder; a ``python`` block is run as a script
  there and must not fail.
* Relative links and their #anchors must resolve.
* No ``| head`` after a command: a reader that stops early makes the writer's
  exit status a race (``head FILE`` is fine); a lint test below checks it.
* Commands that are not meant to be run here (``pip install``, ``git clone``)
  go in ``sh`` blocks, without ``$ `` prompts; a ``$ `` prompt anywhere else
  fails the lint test below.
"""

from __future__ import annotations

import doctest
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
         ROOT / "benchmarks" / "README.md"]
PAGES = [p for p in PAGES if p.exists()]
COPIED = ("samples", "scripts", "docs")
NUMBER = re.compile(r"[-+−]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
EXIT = re.compile(r"\s#\s*exit\s+(\d+)(\s*\(with pipefail\))?\s*$")
RTOL = 1e-9                 # relative tolerance of a quoted number (see the docstring)
WIDER = re.compile(r"<!--\s*docs-test:\s*rtol=([0-9.eE+-]+)\s*\((.+)\)\s*-->")
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*([\w+-]*)")


@dataclass
class Command:
    text: str
    line: int                     # line of the page where the command starts
    expected: list[str] = field(default_factory=list)

    @property
    def status(self) -> int:
        """The exit status the command must have: 0, or N from a trailing '# exit N'."""
        m = EXIT.search(self.text)
        return int(m.group(1)) if m else 0

    @property
    def pipefail(self) -> bool:
        """True when the command says its status holds only under the shell's pipefail."""
        m = EXIT.search(self.text)
        return bool(m and m.group(2))


@dataclass
class Block:
    page: Path
    line: int                     # line of the opening fence
    lang: str
    body: list[str]
    rtol: float = RTOL            # widened by a '<!-- docs-test: rtol=... (why) -->' line

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def blocks(page: Path) -> list[Block]:
    """The fenced code blocks of a Markdown page."""
    out: list[Block] = []
    lines = page.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang = m.group(1), m.group(2), m.group(3)
        start = i
        body = []
        i += 1
        while i < len(lines) and not lines[i].strip().startswith(fence):
            text = lines[i]
            body.append(text[len(indent):] if text.startswith(indent) else text.lstrip())
            i += 1
        wider = WIDER.search(lines[start - 1]) if start else None
        rtol = float(wider.group(1)) if wider else RTOL
        out.append(Block(page, start + 1, lang, body, rtol))
        i += 1
    return out


def commands(block: Block) -> list[Command]:
    cmds: list[Command] = []
    lines = block.body
    i = 0
    while i < len(lines):
        text = lines[i]
        if text.startswith("$ "):
            cmd = Command(text[2:], block.line + 1 + i)
            while cmd.text.endswith("\\") and i + 1 < len(lines):
                i += 1
                cmd.text = cmd.text[:-1] + " " + lines[i].strip()
            cmds.append(cmd)
        elif cmds:
            cmds[-1].expected.append(text)
        else:
            raise AssertionError(f"{block.where}: output before the first '$ ' command")
        i += 1
    for cmd in cmds:                       # a blank line closing the output is layout
        while cmd.expected and not cmd.expected[-1].strip():
            cmd.expected.pop()
    return cmds


def normalise(line: str) -> str:
    """A line as compared: as printed, without its trailing whitespace."""
    return line.rstrip()


_SPACES = re.compile(r" +")


def _value(text: str) -> float:
    return float(text.replace("−", "-"))


def same_line(want: str, got: str, rtol: float = RTOL) -> bool:
    """True when two normalised lines agree: the words exactly, the numbers as values.

    Two numbers agree when they are spelled alike, or when both are decimals of
    the same sign that differ by at most rtol of the larger magnitude.  Integers
    (counts, exit codes, the digits of an id such as P008) and a number's place
    among the words are compared exactly.
    """
    if want == got:
        return True
    wnum, gnum = NUMBER.findall(want), NUMBER.findall(got)
    if len(wnum) != len(gnum):
        return False
    for i, (a, b) in enumerate(zip(NUMBER.split(want), NUMBER.split(got))):
        if a == b:
            continue  # the text between two numbers: exact, but for a number's width
        slack = sum(abs(len(wnum[j]) - len(gnum[j])) for j in (i - 1, i)
                    if 0 <= j < len(wnum))
        if not slack or _SPACES.sub(" ", a) != _SPACES.sub(" ", b) \
                or abs(len(a) - len(b)) > slack:
            return False
    for w, g in zip(wnum, gnum):
        if w == g:
            continue
        if not any(c in w + g for c in ".eE"):
            return False
        a, b = _value(w), _value(g)
        if (w.lstrip()[:1] in "-−") != (g.lstrip()[:1] in "-−"):
            return False
        if abs(a - b) > rtol * max(abs(a), abs(b)):
            return False
    return True


def match(expected: list[str], actual: list[str], rtol: float = RTOL) -> str | None:
    """None when the quoted lines match the output; else what went wrong."""
    act = [normalise(a) for a in actual]
    while act and not act[-1]:
        act.pop()
    segments: list[list[str]] = [[]]
    for line in expected:
        if line.strip() == "...":
            segments.append([])
        else:
            segments[-1].append(normalise(line))
    open_start = expected[0].strip() == "..."
    open_end = expected[-1].strip() == "..."
    pos = 0
    for k, seg in enumerate(segments):
        if not seg:
            continue
        first = k == 0 and not open_start
        last = k == len(segments) - 1 and not open_end
        found = None
        for p in range(pos, len(act) - len(seg) + 1):
            if all(same_line(w, g, rtol) for w, g in zip(seg, act[p:p + len(seg)])) \
                    and (not first or p == 0) \
                    and (not last or p + len(seg) == len(act)):
                found = p
                break
            if first:
                break
        if found is None:
            return explain(seg, act[pos:], first, last, rtol)
        pos = found + len(seg)
    return None


def explain(seg: list[str], act: list[str], first: bool, last: bool,
            rtol: float = RTOL) -> str:
    """The quoted line that was not found, and the closest output line by numbers."""
    for want in seg:
        if any(same_line(want, a, rtol) for a in act):
            continue
        wnum = NUMBER.findall(want)
        words = set(NUMBER.sub(" ", want).split())
        best, score = None, -1
        for a in act:
            s = len(words & set(NUMBER.sub(" ", a).split()))
            if s > score:
                best, score = a, s
        msg = f"quoted line not in the output:\n    quoted: {want}\n    closest: {best}"
        if best is not None:
            anum = NUMBER.findall(best)
            diff = [f"quoted {w}, printed {a}" for w, a in zip(wnum, anum) if w != a]
            if diff or len(wnum) != len(anum):
                msg += f"\n    numbers: {', '.join(diff) or 'a different count'}"
        return msg
    where = "at the start" if first else "at the end" if last else "in this order"
    return "the quoted lines are each in the output, but not together " + where + ":\n    " + \
        "\n    ".join(seg)


def sandbox(tmp_path: Path) -> tuple[Path, dict[str, str]]:
    for name in COPIED:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, tmp_path / name,
                            ignore=shutil.ignore_patterns("__pycache__"))
    bindir = Path(sys.executable).parent
    assert shutil.which("roorient", path=str(bindir)), \
        f"no roorient command in {bindir}: install the package (pip install -e '.[test]')"
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROORIENT_")}
    env["PATH"] = str(bindir) + os.pathsep + env.get("PATH", "")
    env["HOME"] = str(tmp_path / "home")
    env["XDG_CONFIG_HOME"] = str(tmp_path / "home" / ".config")
    env["MPLBACKEND"] = "Agg"
    env.pop("COLUMNS", None)
    return tmp_path, env


def all_blocks(langs: tuple[str, ...]) -> list[Block]:
    return [b for p in PAGES for b in blocks(p) if b.lang in langs]


def test_pages_exist():
    names = {p.name for p in PAGES}
    assert "README.md" in names and len(PAGES) > 5
    assert all_blocks(("console",)), "no console blocks found"


@pytest.mark.parametrize("block", all_blocks(("console",)), ids=lambda b: b.where)
def test_console_block(block: Block, tmp_path: Path):
    cwd, env = sandbox(tmp_path)
    problems = []
    for cmd in commands(block):
        shell = ["bash", "-o", "pipefail", "-c"] if cmd.pipefail else ["bash", "-c"]
        proc = subprocess.run([*shell, cmd.text], cwd=cwd, env=env,
                              capture_output=True, text=True, timeout=300)
        where = f"{block.page.relative_to(ROOT)}:{cmd.line}: $ {cmd.text}"
        if proc.returncode != cmd.status:
            problems.append(f"{where}\n  exit code {proc.returncode}, expected {cmd.status}"
                            f"\n  stderr: {proc.stderr}")
            break
        if cmd.expected:
            why = match(cmd.expected, proc.stdout.splitlines(), block.rtol)
            if why:
                problems.append(f"{where}\n  {why}")
    assert not problems, "\n\n".join(problems)


PYCON_PAGES = [p for p in PAGES if any(b.lang == "pycon" for b in blocks(p))]


@pytest.mark.parametrize("page", PYCON_PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_pycon_blocks(page: Path, tmp_path: Path, monkeypatch):
    """The pycon blocks of a page are one Python session, run in order."""
    cwd, env = sandbox(tmp_path)
    monkeypatch.chdir(cwd)
    globs: dict = {}
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out: list[str] = []
    for block in (b for b in blocks(page) if b.lang == "pycon"):
        text = "\n".join(block.body) + "\n"
        test = doctest.DocTestParser().get_doctest(text, globs, block.where, str(page),
                                                   block.line)
        test.globs = globs                 # DocTest copies them; share one namespace
        runner.run(test, out=out.append, clear_globs=False)
    assert runner.failures == 0, "".join(out)


@pytest.mark.parametrize("block", all_blocks(("python",)), ids=lambda b: b.where)
def test_python_block(block: Block, tmp_path: Path):
    cwd, env = sandbox(tmp_path)
    proc = subprocess.run([sys.executable, "-c", "\n".join(block.body)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{block.where}\n{proc.stderr}"


def test_prompts_only_in_console_blocks():
    """A '$ ' command outside a console block would never be checked."""
    bad = []
    for page in PAGES:
        fenced: set[int] = set()
        for b in blocks(page):
            fenced.update(range(b.line, b.line + len(b.body) + 2))
            if b.lang != "console" and any(x.startswith("$ ") for x in b.body):
                bad.append(f"{b.where}: '$ ' prompt in a '{b.lang or 'plain'}' block")
        for n, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
            if n not in fenced and line.lstrip().startswith("$ roorient"):
                bad.append(f"{page.relative_to(ROOT)}:{n}: '$ roorient' outside a console block")
    assert not bad, "\n".join(bad)


def test_ci_runs_the_readme_test_command():
    """.ci/run runs the README's second Quick-start command verbatim."""
    sh = [b for b in blocks(ROOT / "README.md") if b.lang == "sh"]
    quick = [b.body[0] for b in sh[:2]]
    assert len(quick) == 2 and "pytest" in quick[1], quick
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert quick[1] in ci, f".ci/run does not run {quick[1]!r}"


def test_the_matcher_is_strict():
    out = ["a = 1.5", "b = 2", "c = 3"]
    assert match(["a = 1.5", "b = 2", "c = 3"], out) is None
    assert match(["a  =  1.5", "...", "c = 3"], out) is not None   # whitespace exactly
    assert match(["a = 1.5   ", "...", "c = 3"], out) is None   # but for trailing spaces
    assert match(["a = 1.5", "...", "c = 3"], ["a = 1.5", "x", "c = 3"]) is None
    assert match(["...", "b = 2", "..."], out) is None
    assert match(["a = 1.50", "..."], out) is None            # a number is compared as a value
    assert match(["a = 1.5000000000001", "..."], out) is None   # within RTOL
    assert match(["a = 1.5001", "..."], out) is not None      # outside it
    assert match(["a = -1.5", "..."], out) is not None        # the sign exactly
    assert match(["a: 1.5", "..."], out) is not None          # the words exactly
    assert match(["a = 1.5", "b = 2 3", "..."], out) is not None   # the count of numbers
    assert match(["...", "b = 02", "..."], out) is not None   # integers and ids exactly
    assert match(["a = 1.5", "..."], ["a = 1.5000001"], rtol=1e-6) is None   # a wider rtol
    assert match(["a = 1.5", "c = 3"], out) is not None       # an omission needs '...'
    assert match(["b = 2", "..."], out) is not None           # anchored at the start
    assert match(["...", "b = 2"], out) is not None           # and at the end
    assert match(["...", "c = 3", "...", "a = 1.5"], out) is not None   # in order
    assert "quoted 7, printed 2" in (match(["...", "b = 7", "..."], out) or "")
    table = ["x     │ 0.1 │ 3", "━━━━━━╇━━━━━╇━━"]
    assert match(["x │ 0.1 │ 3", "..."], table) is not None   # a misaligned table (interior.md)
    assert match(["...", "━━━╇━━━━━╇━━"], table) is not None   # the rules exactly
    # a number spelled wider (same value): the spaces beside it absorb the difference only
    assert match(["x     │ 0.10 │ 3", "..."], table) is None
    assert match(["x     │   0.10 │ 3", "..."], table) is not None


LINK = re.compile(r"\]\(([^)\s]+)\)")


def slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    text = heading.strip().lower().replace("`", "")
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    inside = False
    out = set()
    for line in page.read_text(encoding="utf-8").splitlines():
        if FENCE.match(line):
            inside = not inside
        elif not inside and line.startswith("#"):
            out.add(slug(line.lstrip("#")))
    return out


def test_links_and_anchors_resolve():
    bad = []
    for page in PAGES:
        for target in LINK.findall(page.read_text(encoding="utf-8")):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            if not dest.exists():
                bad.append(f"{page.relative_to(ROOT)}: {target}: no such file")
            elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
                bad.append(f"{page.relative_to(ROOT)}: {target}: no such heading")
    assert not bad, "\n".join(bad)


def test_no_pipe_into_head():
    """`cmd | head` races: the writer may see a broken pipe (exit status not 0)."""
    bad = [f"{b.where}: $ {c.text}" for b in all_blocks(("console",)) for c in commands(b)
           if re.search(r"\|\s*head\b", c.text)]
    assert not bad, "\n".join(bad)


def test_readme_tour_counts_its_commands():
    """The tour says how many commands it shows (it said "Seven" and showed nine)."""
    from roorient.cli.main import COMMANDS

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    tour = text.split("## A five-minute tour", 1)[1].split("\n## ", 1)[0]
    words = {"Six": 6, "Seven": 7, "Eight": 8, "Nine": 9, "Ten": 10, "Eleven": 11,
             "Twelve": 12}
    said = re.search(r"\b(" + "|".join(words) + r") commands\b", tour)
    assert said, "the tour does not say how many commands it shows"
    shown = {m for m in re.findall(r"\*\*([a-z]+)\*\*", tour) if m in COMMANDS}
    assert words[said.group(1)] == len(shown), sorted(shown)
