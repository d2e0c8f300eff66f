"""Issue 33, finding 9: README excerpts had gone stale ("sign split", a bias set's name, which
protocols write NAME.events.csv, the bias files' names) and docs/ring-models.md cited a file
that is not in the repository. What a reader copies from the README must be what ringc does: each
fast excerpt is found in README.md or the user guide in docs/ (so a fixed text is what gets compared) and compared with
today's output, line for line; a change of output that the README does not follow fails here."""
from __future__ import annotations

import contextlib
import glob
import io
import json
import re
import shlex
import subprocess
from pathlib import Path

import pytest

from ringc.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))


GUIDE = [ROOT / "docs" / name for name in ("getting-started.md", "chip-guide.md", "validation.md", "performance.md",
                                           "study.md")]


def readme() -> str:
    """README.md and the user guide it continues into (docs/), in reading order: an excerpt may
    live on either since the README became a front page (issue 32)."""
    return "\n".join(path.read_text(encoding="utf-8") for path in (README, *GUIDE))


def flat(text: str) -> str:
    """Prose with its line breaks as spaces (a README sentence wraps anywhere)."""
    return " ".join(text.split())


def fenced_after(marker: str) -> list[str]:
    """The lines of the first fenced block after the README line containing marker."""
    lines = readme().splitlines()
    start = next(i for i, line in enumerate(lines) if marker in line)
    opening = next(i for i in range(start, len(lines)) if lines[i].startswith("```"))
    closing = next(i for i in range(opening + 1, len(lines)) if lines[i].startswith("```"))
    return lines[opening + 1:closing]


def found(pattern: str) -> re.Match:
    match = re.search(pattern, flat(readme()))
    assert match, f"README.md and docs/ no longer have the excerpt {pattern!r}"
    return match


def ringc(*argv) -> tuple[int, str, str]:
    """`ringc ARGV` in this process: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def in_order(excerpt: list[str], output: list[str]) -> list[str]:
    """The excerpt's lines missing from output (each an exact line, in the excerpt's order)."""
    missing, at = [], 0
    for line in excerpt:
        try:
            at = output.index(line, at) + 1
        except ValueError:
            missing.append(line)
    return missing


# -- the tour -------------------------------------------------------------------------------------

def tour_commands() -> list[str]:
    """Every `ringc ...` line of README's bash blocks (continuations joined, comments and redirections cut)."""
    commands = []
    for block in re.findall(r"```bash\n(.*?)```", readme(), re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = re.split(r"\s[<>]\s|\s#", line)[0].strip()
            if line.startswith("ringc "):
                commands.append(line)
    return commands


@pytest.mark.parametrize("command", tour_commands())
def test_every_command_of_the_tour_is_accepted_by_the_parser(command):
    with contextlib.redirect_stderr(io.StringIO()) as err, contextlib.redirect_stdout(io.StringIO()):
        try:
            build_parser().parse_args(shlex.split(command)[1:])
        except SystemExit as exit_:
            assert exit_.code == 0, err.getvalue()


# -- `ringc demo` ---------------------------------------------------------------------------------

@pytest.mark.long
def test_the_demo_prints_what_the_readme_shows(tmp_path):
    excerpt = fenced_after("`ringc demo` prints")
    code, out, _ = ringc("demo", "-o", tmp_path / "demo")
    assert code == 0 and in_order(excerpt, out.splitlines()) == []


# -- the DYNAP-SE1 report and the files of a compile ----------------------------------------------

@pytest.fixture(scope="module")
def ring40_report() -> list[str]:
    code, out, _ = ringc("check", ROOT / "specs" / "dynapse1_ring40.yaml", "--target", "dynapse1")
    assert code == 0
    return out.splitlines()


def test_the_dynapse1_report_excerpt_is_todays_report(ring40_report):
    excerpt = fenced_after("For the paper's mapping:")
    assert in_order(excerpt, ring40_report) == []


def test_the_mismatch_figure_the_readme_quotes_is_the_reports(ring40_report):
    match = found(r"neuron alone at its core's DC \(noise-free, chip 0's 1024 neurons\): ([0-9.]+) for the "
                  r"`dynapse1_ring40` core \(median ([0-9]+) Hz\)")
    (line,) = [x for x in ring40_report if x.strip().startswith("U0-C0: rate CV")]
    cv, median = re.search(r"rate CV ([0-9.]+), median ([0-9.]+) Hz", line).groups()
    assert (cv, round(float(median))) == (match.group(1), int(match.group(2)))


@pytest.fixture(scope="module")
def chip(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("readme") / "chip"
    code, _, _ = ringc("compile", ROOT / "specs" / "dynapse1_ring40.yaml", "--target", "dynapse1", "-o", out)
    assert code == 0
    return out


def test_the_netparser_network_file_is_as_quoted(chip):
    match = found(r"`network\.txt` \(`([^`]+)`; the cue enters as chip `(U\d+)`\)")
    lines = (chip / "network.txt").read_text().splitlines()
    assert match.group(1) in lines and any(line.startswith(match.group(2) + "-") for line in lines)


def test_the_netparser_bias_file_is_named_and_written_as_quoted(chip):
    name, *quoted = found(r"the cue enters as chip `U\d+`\) and `([^`]+)` \(`([^`]+)`, `([^`]+)`").groups()
    assert (chip / name).is_file(), f"{name} is not among {sorted(p.name for p in chip.iterdir())}"
    assert set(quoted) <= set((chip / name).read_text().splitlines())


def test_the_samna_folder_holds_the_files_the_readme_names(chip):
    """Every file of DIR/samna/ is named in README's paragraph about it, and every bias file it names is there."""
    paragraph = found(r"\*\*`DIR/samna/`\*\*(.*?)```").group(1)
    named = set(re.findall(r"`([\w.-]+\.(?:json|txt|py|md))`", paragraph))
    written = {p.name for p in (chip / "samna").iterdir()}
    assert written <= named and {n for n in named if n.startswith("biases")} <= written, (written, named)


def test_the_samna_text_and_json_biases_are_as_quoted(chip):
    """The quoted line of the text format is one of the file's (whatever its name), 25 biases a core."""
    quoted = found(r"`set_parameters_in_txt_file`: `([^`]+)`").group(1)
    texts = [p for p in (chip / "samna").glob("biases*.txt")]
    assert len(texts) == 1 and quoted in texts[0].read_text().splitlines()
    per_core = found(r"each used core's (\d+) biases").group(1)
    rows = json.loads((chip / "samna" / "biases.json").read_text())["parameters"]
    assert len([r for r in rows if (r["chip"], r["core"]) == (0, 0)]) == int(per_core)


def _import_biases_help() -> str:
    sub = next(a for a in build_parser()._subparsers._group_actions if a.choices and "import-biases" in a.choices)
    return flat(sub.choices["import-biases"].format_help())


def test_import_biases_help_names_the_three_format_families():
    """The families the README bullet is held to (next test) are the ones --help names."""
    help_text = _import_biases_help()
    assert all(name in help_text for name in ("dynapse1utils", "netparser", "CortexControl"))


def test_import_biases_is_described_with_every_format_it_reads():
    """README's bullet names each format family the command's --help names."""
    bullet = found(r"- `ringc import-biases FILE`: (.*?) -> the YAML").group(1)
    assert [name for name in ("dynapse1utils", "netparser", "CortexControl") if name not in bullet] == []


# -- chip protocols: what each writes, what each says ---------------------------------------------

PROTOCOLS = ("drift", "translation", "velocity-sweep", "acceleration")


def events_claim() -> set[str]:
    """The protocols README says write NAME.events.csv (no protocol named: all of them)."""
    text = flat(readme())
    at = found(r"\swrites?\s+`NAME\.events\.csv`").start()
    claim = re.split(r"[:;(.]", text[:at])[-1]          # the clause that says who writes it
    named = {p for p in PROTOCOLS if re.search(rf"\b{re.escape(p)}\b", claim)}
    return named or set(PROTOCOLS)


@pytest.fixture(scope="module")
def protocol_runs(tmp_path_factory) -> dict[str, tuple[Path, str]]:
    """The two quickest protocols, one of a single run (translation), one of many (drift): (folder, what it printed)."""
    base = tmp_path_factory.mktemp("protocols")
    runs = {}
    for name in ("translation", "drift"):
        code, out, err = ringc("run", ROOT / "specs" / "dynapse1_ring40.yaml", "--target", "dynapse1", "--protocol", name,
                               "-o", base / name)
        assert code == 0, err
        runs[name] = (base / name, out + err)
    return runs


def test_the_protocols_the_readme_names_write_an_events_file(protocol_runs):
    claimed = events_claim()
    for name, (out, _) in protocol_runs.items():
        assert (out / f"{name}.events.csv").is_file() == (name in claimed), name


def test_every_chip_command_names_its_emulated_chip_as_quoted(protocol_runs):
    quoted = found(r"prints `(emulated chip: mismatch seed) N \(\.\.\.\)`").group(1)
    for _, printed in protocol_runs.values():
        assert re.search(rf"^{quoted} \d+ \(the spec's simulation\.seed", printed, re.M), printed


# -- validation messages --------------------------------------------------------------------------

@pytest.fixture
def paper_spec_text() -> str:
    return (ROOT / "specs" / "paper_ring120.yaml").read_text()


def _check_err(tmp_path, text: str) -> str:
    path = tmp_path / "x.yaml"
    path.write_text(text)
    return ringc("check", path)[2]


def test_the_quoted_range_and_dimension_messages_are_todays(tmp_path, paper_spec_text):
    at_most = found(r"in the unit you wrote: `(expected at most 360 deg \(got '1000 deg'\))`").group(1)
    voltage = found(r"a unit of another dimension is named \(`('10 mV', which is a voltage)`\)").group(1)
    assert at_most in _check_err(tmp_path, paper_spec_text.replace("  angle: 90 deg ", "  angle: 1000 deg"))
    assert voltage in _check_err(tmp_path, paper_spec_text.replace("    tau_m: 10 ms ", "    tau_m: 10 mV "))


def test_the_quoted_cross_field_warning_is_todays(tmp_path, paper_spec_text):
    """The location depends on the file (README: x.yaml:6:19): compared from the field on."""
    quoted = found(r"`x\.yaml:\d+:\d+: (ring\.neuron\.tau_syn: warning: [^`]*?) \.\.\.`").group(1)
    err = _check_err(tmp_path, paper_spec_text.replace("    tau_syn: 10 ms ", "    tau_syn: 0.5 ms "))
    assert re.search(r"x\.yaml:\d+:\d+: " + re.escape(quoted), err), err


def test_the_quoted_cost_refusal_is_todays(tmp_path, paper_spec_text):
    gib = found(r"`neurons: 100000` is refused in [0-9.]+ s \(\"(about \d+ GiB)\"\)").group(1)
    spec = tmp_path / "big.yaml"
    spec.write_text(paper_spec_text.replace("  neurons: 120 ", "  neurons: 100000"))
    code, _, err = ringc("compile", spec, "-o", tmp_path / "out")
    assert code == 2 and gib in err and not (tmp_path / "out").exists()


# -- the IR and the schema ------------------------------------------------------------------------

def test_the_quoted_projection_is_in_the_paper_chips_ir():
    quoted = found(r"`ringc ir` shows them, e\.g\. `([^`]+)`").group(1)
    code, out, _ = ringc("ir", ROOT / "specs" / "dynapse1_paper_chip.yaml", "--target", "dynapse1")
    assert code == 0 and quoted in out


def test_the_spec_sections_the_readme_lists_are_the_schemas():
    sections = found(r"Sections: (.*?) The bundled specs").group(1)
    named = set(re.findall(r"`([a-z_]+(?:\.[a-z0-9_]+)?)` \(", sections)) | set(re.findall(r"`([a-z_]+)`,", sections))
    code, out, _ = ringc("schema")
    schema = json.loads(out)
    top = set(schema["properties"])
    for name in named - {"none", "constant", "list", "runtime", "cpp_standalone", "numpy", "cython"}:
        head, _, tail = name.partition(".")
        assert head in top, name
        if tail:
            targets = schema["$defs"][schema["properties"]["targets"]["$ref"].rsplit("/", 1)[1]]
            assert tail in targets["properties"], name


# -- cited paths ----------------------------------------------------------------------------------

def _top_level() -> set[str]:
    """The repository's own top-level names (a fresh clone's), not what a checkout has gathered."""
    try:
        files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, timeout=20).stdout.split()
    except (OSError, subprocess.SubprocessError):
        files = []
    return {f.split("/")[0] for f in files} or {"ringc", "tests", "docs", "specs", "targets", "examples", "benchmarks",
                                                ".ci", "README.md", "pyproject.toml"}


def _expand(path: str) -> list[str]:
    """`targets/{brian2,dynapse1}` -> both paths."""
    match = re.search(r"\{([^{}]*)\}", path)
    if not match:
        return [path]
    return [p for part in match.group(1).split(",") for p in _expand(path[:match.start()] + part + path[match.end():])]


def cited_paths() -> list[tuple[str, int, str]]:
    """(document, line, path) for every repository path README.md and docs/*.md cite: in `code`,
    in links, in fenced blocks; a path counts when it starts at a top-level name of the
    repository or climbs out of the folder (../)."""
    top, out = _top_level(), []
    token = re.compile(r"`([^`\n]+)`|\]\(([^)\s]+)\)")
    for doc in (README, *DOCS):
        fenced = False
        for number, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1):
            if line.startswith("```"):
                fenced = not fenced
                continue
            texts = [line] if fenced else [m.group(1) or m.group(2) for m in token.finditer(line)]
            for word in (w.strip(",;:()'\"").rstrip(".") for text in texts for w in text.split()):
                first = word.split("/")[0]
                if "://" in word or "/" not in word or not (first in top or first in ("..", ".")):
                    continue
                out.append((doc.relative_to(ROOT).as_posix(), number, word))
    return out


def _exists(doc: str, path: str) -> bool:
    for candidate in _expand(path):
        for base in (ROOT, (ROOT / doc).parent):
            target = (base / candidate).resolve()
            inside = target == ROOT or ROOT in target.parents
            if inside and (target.exists() or glob.glob(str(target))):
                break
        else:
            return False
    return True


@pytest.mark.parametrize("doc, line, path", [pytest.param(*c, id=f"{c[0]}:{c[1]}:{c[2]}") for c in cited_paths()])
def test_every_repository_path_the_docs_cite_exists(doc, line, path):
    assert _exists(doc, path), f"{doc}:{line}: `{path}` is not in the repository"


def test_the_path_scan_sees_the_docs_citations():
    """The scan itself: it finds the paths the documents are known to cite (a regex gone blind passes
    every file), and the one ring-models.md cited outside the repository is gone."""
    cited = {(doc, path) for doc, _, path in cited_paths()}
    assert ("docs/getting-started.md", "tests/cli/test_bad_input_corpus.py") in cited
    assert ("docs/samna.md", "tests/targets/dynapse1/test_samna_bundle.py") in cited
    assert not [path for doc, path in cited if doc == "docs/ring-models.md" and path.startswith("../")]
