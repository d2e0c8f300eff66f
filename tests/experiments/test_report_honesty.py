"""Issue 33, finding 8: the paper protocol's wide regime gave bounded 5.47, unbounded 2.73 deg,
p = 7.5e-34 (the opposite of the paper), and neither the summary line nor report.md said which ring
won; report.md's one "ringc" column mixed the numbers of two specs. A p-value is only read right
beside the ring it favours and the paper's claim, and a number only beside the spec it came from.
Synthetic result files (the form `ringc experiment` writes): no simulation."""
from __future__ import annotations

import json

from ringc.cli import main
from ringc.experiments.study import PAPER
from ringc.experiments.study_outputs import summary_lines


def _stat(mean: float, sd: float, n: int) -> dict:
    return {"mean": mean, "sd": sd, "n": n}


def _regime(bounded: float, unbounded: float, p: float, n: int, source: str = "numpy") -> dict:
    return {"source": source, "bounded": _stat(bounded, 3.0, n), "unbounded": _stat(unbounded, 2.0, n),
            "paired": {"t_test_p": p, "wilcoxon_p": p * 10, "n": n}}


def neck_paper_result(spec: str = "icub_neck_yaw_calibrated_map") -> dict:
    """The run of the issue: limited as the paper, wide the opposite (unbounded better)."""
    return {"experiment": "neck_paper", "protocol": "paper", "spec": spec, "trials": 1, "seeds": [0],
            "duration_s": 13.95, "paper": PAPER["neck"],
            "regimes": {"limited": _regime(4.9, 5.3, 0.2, 167), "wide": _regime(5.47, 2.73, 7.5e-34, 277)}}


def neck_result(spec: str = "icub_neck_yaw_calibrated") -> dict:
    """README's measured study: wide as the paper; limited significant where the paper's was not."""
    return {"experiment": "neck", "spec": spec, "trials": 20, "seeds": list(range(20)), "duration_s": 12.0,
            "paper": PAPER["neck"],
            "regimes": {"limited": _regime(6.08, 7.51, 0.038, 20), "wide": _regime(8.42, 22.09, 3.3e-7, 20)}}


def _line(lines: list[str], regime: str) -> str:
    (line,) = [x for x in lines if x.startswith(f"neck {regime}")]
    return line


def test_the_paper_protocol_line_says_the_unbounded_ring_won_and_the_paper_is_not_reproduced():
    wide = _line(summary_lines(neck_paper_result()), "wide")
    assert "unbounded better by 2.74 deg" in wide and "p = 7.5e-34" in wide
    assert "paper: bounded better (10.7 +- 5.4 vs 12.4 +- 8.6 deg, p = 0.007)" in wide
    assert wide.endswith("not reproduced: unbounded better")


def test_the_study_protocol_line_says_which_ring_won_and_whether_the_paper_is_reproduced():
    lines = summary_lines(neck_result())
    wide, limited = _line(lines, "wide"), _line(lines, "limited")
    assert "bounded better by 13.67 deg" in wide and wide.endswith("reproduced") and "not reproduced" not in wide
    assert "paper: bounded better, not significantly (4.6 +- 3.2 vs 5.2 +- 3.8 deg, p = 0.14)" in limited
    assert limited.endswith("not reproduced: p = 0.038, significant where the paper's p = 0.14 was not")


def test_neck3_lines_name_the_ring_each_p_value_favours():
    result = {"experiment": "neck3", "regimes": {"wide": {"source": "numpy", "joints": {
        "neck_roll": {"bounded": _stat(9.0, 1.0, 2), "unbounded": _stat(4.0, 1.0, 2), "paired": {"t_test_p": 0.03}}}}}}
    (line,) = summary_lines(result)
    assert "unbounded better by 5.00 deg, paired t p = 0.03" in line


def _table(md: str) -> list[list[str]]:
    rows = [line for line in md.splitlines() if line.startswith("| ")]
    return [[cell.strip() for cell in row.strip("|").split("|")] for row in rows]


def test_the_report_gives_direction_and_verdict_and_names_the_spec_of_every_row(tmp_path):
    study = tmp_path / "study"
    study.mkdir()
    (study / "neck.json").write_text(json.dumps(neck_result("spec_a")))
    (study / "neck_paper.json").write_text(json.dumps(neck_paper_result("spec_b")))
    assert main(["report", str(study)]) == 0
    header, _, *rows = _table((study / "report.md").read_text())
    assert header == ["quantity", "paper", "ringc", "reproduced", "ringc spec"]
    specs = {tuple(row[:1]): row[-1] for row in rows}
    assert all(spec == "`spec_b`" for (q,), spec in specs.items() if "paper protocol" in q)
    assert all(spec == "`spec_a`" for (q,), spec in specs.items() if "paper protocol" not in q)
    verdicts = {row[0]: row[1:4] for row in rows if "which ring is better" in row[0]}
    paper, ringc, reproduced = verdicts["neck wide, which ring is better, paper protocol"]
    assert paper.startswith("bounded better") and ringc.startswith("unbounded better (5.47 vs 2.73 deg)")
    assert "p = 7.5e-34 (t)" in ringc and reproduced == "not reproduced: unbounded better"
    assert verdicts["neck wide, which ring is better"][2] == "reproduced"
    page = (study / "report.html").read_text()
    assert "<th>reproduced</th><th>ringc spec</th>" in page and "not reproduced: unbounded better" in page
    assert "<td>spec_b</td>" in page


def test_a_short_run_reproduces_nothing_without_saying_so(tmp_path):
    study = tmp_path / "study"
    study.mkdir()
    short = {**neck_result(), "trials": 2, "duration_s": 4.0}
    (study / "neck.json").write_text(json.dumps(short))
    assert main(["report", str(study)]) == 0
    rows = {row[0]: row for row in _table((study / "report.md").read_text())}
    assert rows["neck wide, which ring is better"][3] == "reproduced (short form)"
    assert _line(summary_lines(short), "wide").endswith(": reproduced (short form)")


def test_ring360_is_judged_against_the_papers_bound(tmp_path):
    result = {"experiment": "ring360", "spec": "paper_ring120", "trials": 20, "seeds": list(range(20)),
              "duration_s": 1.0, "paper": PAPER["ring360"], "mae_deg": _stat(5.4, 1.0, 20)}
    assert summary_lines(result)[0].endswith("(paper: < 5 deg): not reproduced: 5.40 >= 5 deg")
    study = tmp_path / "study"
    study.mkdir()
    (study / "ring360.json").write_text(json.dumps({**result, "mae_deg": _stat(4.35, 1.69, 20)}))
    assert main(["report", str(study)]) == 0
    assert "| ring360 MAE | < 5 deg | 4.35 +- 1.69 deg (n=20) | reproduced | `paper_ring120` |" in (
        study / "report.md").read_text()


def _size(name: str, mae: dict[int, float]) -> dict:
    return {"experiment": name, "protocol": "paper" if name == "size_paper" else "study", "spec": "s", "regime": "wide",
            "trials": 1 if name == "size_paper" else 5, "duration_s": 13.95 if name == "size_paper" else 12.0,
            "source": "numpy", "seeds": [0], "paper": PAPER["size"], "calibrate_each": True,
            "per_size": [{"neurons": n, "g_sin": 0.1, "gain": 1.0, "margin_deg": 35.5, "mae_deg": _stat(m, 1.0, 5),
                          "peak_rate_hz": _stat(100.0, 1.0, 5)} for n, m in mae.items()]}


def test_the_size_curve_is_judged_saturated_by_60_on_each_protocol(tmp_path):
    study = tmp_path / "study"
    study.mkdir()
    (study / "size.json").write_text(json.dumps(_size("size", {60: 9.5, 120: 7.34})))
    (study / "size_paper.json").write_text(json.dumps(_size("size_paper", {60: 9.43, 120: 5.33})))
    assert main(["report", str(study)]) == 0
    rows = {row[0]: row for row in _table((study / "report.md").read_text())}
    assert rows["size: MAE vs N"][3] == "reproduced: N = 60 / N = 120 = 1.29 (saturated: <= 1.3)"
    assert rows["size: MAE vs N, paper protocol"][3] == "not reproduced: N = 60 / N = 120 = 1.77 (saturated: <= 1.3)"


def test_the_rate_curve_is_judged_by_where_its_minimum_lies(tmp_path):
    def rate(points):
        return {"experiment": "rate", "spec": "s", "regime": "wide", "trials": 5, "duration_s": 12.0, "seeds": [0],
                "paper": PAPER["rate"], "per_drive": [{"drive": d, "peak_rate_hz": _stat(hz, 1.0, 5),
                                                        "mae_deg": _stat(mae, 1.0, 5)} for d, hz, mae in points]}

    study = tmp_path / "study"
    study.mkdir()
    (study / "rate.json").write_text(json.dumps(rate([(1.1, 35, 42.7), (2.0, 90, 7.6), (5.0, 201, 11.7)])))
    assert main(["report", str(study)]) == 0
    row = {r[0]: r for r in _table((study / "report.md").read_text())}["rate: MAE vs peak rate"]
    assert row[3].startswith("reproduced: lowest MAE 7.6 deg at 90 Hz")
    (study / "rate.json").write_text(json.dumps(rate([(1.1, 35, 5.0), (2.0, 90, 7.6), (5.0, 201, 11.7)])))
    assert main(["report", str(study)]) == 0
    row = {r[0]: r for r in _table((study / "report.md").read_text())}["rate: MAE vs peak rate"]
    assert row[3].startswith("not reproduced: lowest MAE 5.0 deg at 35 Hz")
