"""Results JSON, figures and the `ringc report DIR` page of the simulation study."""
from __future__ import annotations

import html
import json
import math
from pathlib import Path

import numpy as np

from ..fileio import make_dir, write_json, write_text
from ..results import public


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: Path) -> Path:
    from ..analysis.plot import save_figure

    return save_figure(plt, fig, path, dpi=100)


def figures(result: dict, out: Path) -> list[Path]:
    """The experiment's figure (FIGURES), written into out; none for an experiment without one."""
    draw = FIGURES.get(result["experiment"])
    return [draw(_plt(), result, out)] if draw else []


def _neck_figure(plt, result: dict, out: Path) -> Path:
    """Fig. 4 form: both regimes' first trial, bounded and unbounded, and the MAE per 1 s window."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), gridspec_kw={"width_ratios": [3, 1.3]})
    for row, regime in enumerate(("limited", "wide")):
        runs = result["_results"][regime]
        ax = axes[row][0]
        t, truth = runs["bounded"][0]["_truth"]
        ax.plot(t, np.degrees(truth), color="k", lw=1.5, label="ground truth (MuJoCo)" if
                runs["trajectories"][0].source == "mujoco" else "ground truth")
        for model, color in (("unbounded", "tab:orange"), ("bounded", "tab:red")):
            tt, angle = runs[model][0]["_trace"]
            ax.plot(tt, np.degrees(np.unwrap(angle)), color=color, lw=1.0, label=model)
        for limit in (-50, 50):
            ax.axhline(limit, color="0.5", lw=0.7, ls=":")
        ax.set_ylabel(f"{regime}: angle (deg)")
        ax.legend(fontsize=7, loc="upper right")
        ax2 = axes[row][1]
        for model, color in (("unbounded", "tab:orange"), ("bounded", "tab:red")):
            w = result["regimes"][regime]["window_mae_deg"][model]
            ax2.plot(np.arange(len(w)) + 0.5, w, "o-", color=color, ms=3, label=model)
        ax2.set_ylabel("MAE per 1 s window (deg)")
    axes[1][0].set_xlabel("time (s)")
    axes[1][1].set_xlabel("window (s)")
    return _save(plt, fig, out / "neck.png")


def _neck3_figure(plt, result: dict, out: Path) -> Path:
    """Each neck joint's first trial in both regimes, bounded and unbounded."""
    joints = result["joints"]
    fig, axes = plt.subplots(2, len(joints), figsize=(4 * len(joints), 6), squeeze=False)
    for row, regime in enumerate(("limited", "wide")):
        for col, joint in enumerate(joints):
            runs = result["_results"][regime][joint]
            ax = axes[row][col]
            t, truth = runs["bounded"][0]["_truth"]
            ax.plot(t, np.degrees(truth), color="k", lw=1.5, label="ground truth")
            for model, color in (("unbounded", "tab:orange"), ("bounded", "tab:red")):
                tt, angle = runs[model][0]["_trace"]
                ax.plot(tt, np.degrees(np.unwrap(angle)), color=color, lw=1.0, label=model)
            for limit in result["limits_deg"][joint]:
                ax.axhline(limit, color="0.5", lw=0.7, ls=":")
            ax.set_title(f"{joint}, {regime}", fontsize=9)
            ax.set_xlabel("time (s)")
        axes[row][0].set_ylabel("angle (deg)")
    axes[0][0].legend(fontsize=7, loc="upper right")
    return _save(plt, fig, out / "neck3.png")


def _neck_paper_figure(plt, result: dict, out: Path) -> Path:
    """The paper's protocol: its one trajectory per regime, bounded and unbounded, with their MAE."""
    fig, axes = plt.subplots(2, 1, figsize=(11, 6))
    for ax, regime in zip(axes, ("limited", "wide")):
        runs = result["_results"][regime]
        t, truth = runs["bounded"][0]["_truth"]
        ax.plot(t, np.degrees(truth), color="k", lw=1.5, label=f"ground truth ({result['regimes'][regime]['source']})")
        for model, color in (("unbounded", "tab:orange"), ("bounded", "tab:red")):
            r = result["regimes"][regime][model]
            tt, angle = runs[model][0]["_trace"]
            ax.plot(tt, np.degrees(np.unwrap(angle)), color=color, lw=1.0,
                    label=f"{model}: {r['mean']:.2f} +- {r['sd']:.2f} deg")
        ax.set_ylabel(f"paper {regime}: angle (deg)")
        ax.legend(fontsize=7, loc="upper right")
    axes[1].set_xlabel("time (s)")
    return _save(plt, fig, out / "neck_paper.png")


def _curve_figure(plt, result: dict, out: Path) -> Path:
    """MAE (mean +- SD) against N (size, size_paper) or against the bump's peak rate (rate)."""
    name = result["experiment"]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    rows = result["per_drive"] if name == "rate" else result["per_size"]
    x = [r["peak_rate_hz"]["mean"] for r in rows] if name == "rate" else [r["neurons"] for r in rows]
    y = [r["mae_deg"]["mean"] for r in rows]
    sd = [r["mae_deg"]["sd"] for r in rows]
    ax.errorbar(x, y, yerr=sd, fmt="o-", color="k", capsize=3)
    ax.set_xlabel("bump peak rate (Hz)" if name == "rate" else "neurons N")
    ax.set_ylabel("MAE (deg), mean +- SD" + (" over samples" if name == "size_paper" else " over trials"))
    return _save(plt, fig, out / f"{name}.png")


def _ring360_figure(plt, result: dict, out: Path) -> Path:
    """The unbounded ring's first trial against the joint angle."""
    fig, ax = plt.subplots(figsize=(7, 3.5))
    r = result["_results"][0]
    t, truth = r["_truth"]
    tt, angle = r["_trace"]
    ax.plot(t, np.degrees(truth), color="k", label="ground truth")
    ax.plot(tt, np.degrees(np.unwrap(angle)), color="tab:blue", label="decoded (PVA)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (deg)")
    ax.legend(fontsize=8)
    return _save(plt, fig, out / "ring360.png")


FIGURES = {
    "neck": _neck_figure,
    "neck3": _neck3_figure,
    "neck_paper": _neck_paper_figure,
    "size": _curve_figure,
    "rate": _curve_figure,
    "size_paper": _curve_figure,
    "ring360": _ring360_figure,
}


def write_experiment(result: dict, out_dir: str | Path, plot: bool = True) -> list[Path]:
    out = Path(out_dir)
    make_dir(out)
    paths = [write_json(out / f"{result['experiment']}.json", public(result))]
    return paths + (figures(result, out) if plot else [])


def summary_lines(result: dict) -> list[str]:
    """One line per result; every p-value with the ring it favours, and the paper's claim beside it
    with whether this run reproduces it (a p-value alone read as agreement when the opposite ring won)."""
    name = result["experiment"]
    if name == "ring360":
        m = result["mae_deg"]
        return [f"ring360: MAE {m['mean']:.2f} +- {m['sd']:.2f} deg over {m['n']} trials (paper: < 5 deg): "
                f"{_flagged(ring360_verdict(result), name, result)}"]
    if name in ("neck", "neck_paper"):
        lines = []
        for regime, r in result["regimes"].items():
            b, u, p = r["bounded"], r["unbounded"], r["paired"]
            paper = result["paper"][regime]
            how = (f", paper protocol ({r['source']}, one trajectory, {b['n']} samples of 50 ms)"
                   if name == "neck_paper" else f" ({r['source']}, {b['n']} trials)")
            lines.append(f"neck {regime}{how}: bounded {_stat(b)} deg, unbounded {_stat(u)} deg: "
                         f"{better_by(b, u)}, paired t p = {p['t_test_p']:.3g}"
                         + (f", Wilcoxon p = {p['wilcoxon_p']:.3g}" if name == "neck_paper" else "")
                         + f"; paper: {paper_claim(paper)}: {_flagged(neck_verdict(paper, b, u, p), name, result)}")
        return lines
    if name == "neck3":
        lines = []
        for regime, r in result["regimes"].items():
            for joint, x in r["joints"].items():
                b, u, p = x["bounded"], x["unbounded"], x["paired"]
                lines.append(f"neck3 {regime} {joint} ({r['source']}, {b['n']} trials): bounded {_stat(b)} deg, "
                             f"unbounded {_stat(u)} deg: {better_by(b, u)}, paired t p = {p['t_test_p']:.3g}")
        return lines
    rows = result["per_drive"] if name == "rate" else result["per_size"]
    key = "drive" if name == "rate" else "neurons"
    return [f"{name}: " + "; ".join(
        f"{key} {r[key]:g}: MAE {r['mae_deg']['mean']:.2f} deg" + (f" at {r['peak_rate_hz']['mean']:.0f} Hz"
                                                                   if name == "rate" else "") for r in rows)]


ALPHA = 0.05
"""The level at which a paired test counts as a difference: the paper reads its p = 0.007 (wide
motion) as the bounded ring being better and its p = 0.14 (limited motion) as no clear difference."""


def _mean(record) -> float | None:
    """The mean of a statistics record ({mean, sd, n}) or of the paper's text "4.6 +- 3.2" (None
    when there is none: nothing decoded, or a paper figure without a number)."""
    value = record.get("mean") if isinstance(record, dict) else str(record).split("+-")[0].replace("deg", "")
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def better(bounded, unbounded) -> str:
    """Which ring tracked better (the lower mean error): 'bounded better', 'unbounded better',
    'neither better' (equal means) or 'n/a' when a mean is missing."""
    b, u = _mean(bounded), _mean(unbounded)
    if b is None or u is None:
        return "n/a"
    return "bounded better" if b < u else "unbounded better" if u < b else "neither better"


def better_by(bounded, unbounded) -> str:
    """'unbounded better by 2.74 deg': the winner and its margin, as a summary line says it."""
    winner = better(bounded, unbounded)
    if winner in ("n/a", "neither better"):
        return winner + (" (nothing decoded)" if winner == "n/a" else "")
    return f"{winner} by {abs(_mean(bounded) - _mean(unbounded)):.2f} deg"


def paper_claim(paper: dict) -> str:
    """The paper's finding for one regime in words: which ring was better, whether its p-value
    says so at ALPHA, and its numbers ('bounded better (10.7 +- 5.4 vs 12.4 +- 8.6 deg, p = 0.007)')."""
    winner, p = better(paper.get("bounded"), paper.get("unbounded")), paper.get("p")
    words = winner if not isinstance(p, (int, float)) or p < ALPHA else f"{winner}, not significantly"
    return f"{words} ({paper.get('bounded')} vs {paper.get('unbounded')} deg, p = {p})"


def neck_verdict(paper: dict, bounded: dict, unbounded: dict, paired: dict) -> str:
    """'reproduced' when this run finds the paper's better ring and the same verdict of its paired
    t-test at ALPHA (a difference where the paper found one, none where it found none); otherwise
    'not reproduced' and why."""
    claimed, found = better(paper.get("bounded"), paper.get("unbounded")), better(bounded, unbounded)
    paper_p, p = paper.get("p"), paired.get("t_test_p")
    if claimed == "n/a" or not isinstance(paper_p, (int, float)):
        return "no paper figure to compare"
    if found == "n/a":
        return "not reproduced: nothing decoded"
    if found != claimed:
        return f"not reproduced: {found}"
    if (p < ALPHA) != (paper_p < ALPHA):
        why = (f"p = {p:.3g}, not significant" if p >= ALPHA
               else f"p = {p:.3g}, significant where the paper's p = {paper_p} was not")
        return f"not reproduced: {why}"
    return "reproduced"


SATURATED_BY = (60, 120, 1.3)
"""The paper's size curve saturates by N = 60: read as MAE(N = 60) <= 1.3 x MAE(N = 120)."""


def size_verdict(result: dict) -> str:
    """'reproduced' when the size curve has saturated by N = 60 (SATURATED_BY), with the ratio."""
    small, large, factor = SATURATED_BY
    mae = {r["neurons"]: _mean(r["mae_deg"]) for r in result["per_size"]}
    sizes = {r["neurons"] for r in result["per_size"]}
    if not {small, large} <= sizes:
        return f"no N = {small} and N = {large} to compare"
    if mae[small] is None or mae[large] is None:
        return f"not reproduced: nothing decoded at N = {small if mae[small] is None else large}"
    if mae[large] == 0:
        return "reproduced" if mae[small] == 0 else f"not reproduced: N = {large} scores 0 deg, N = {small} does not"
    ratio = mae[small] / mae[large]
    words = "reproduced" if ratio <= factor else "not reproduced"
    return f"{words}: N = {small} / N = {large} = {ratio:.2f} (saturated: <= {factor:g})"


BEST_RATE_HZ = (70.0, 140.0)
"""The paper's "~100 Hz minimises the error", read as: the lowest MAE at a peak rate of 70-140 Hz."""


def rate_verdict(result: dict) -> str:
    """'reproduced' when the best rate is near 100 Hz (BEST_RATE_HZ) and the lowest rate scores worse."""
    points = [(_mean(r["peak_rate_hz"]), _mean(r["mae_deg"])) for r in result["per_drive"]]
    points = sorted((hz, mae) for hz, mae in points if hz is not None and mae is not None)
    if len(points) < 2:
        return "not reproduced: fewer than two rates decoded"
    best_hz, best_mae = min(points, key=lambda p: p[1])
    low_hz, low_mae = points[0]
    near = BEST_RATE_HZ[0] <= best_hz <= BEST_RATE_HZ[1]
    words = "reproduced" if near and low_mae > best_mae else "not reproduced"
    return (f"{words}: lowest MAE {best_mae:.1f} deg at {best_hz:.0f} Hz (near 100: {BEST_RATE_HZ[0]:g}-"
            f"{BEST_RATE_HZ[1]:g} Hz), {low_mae:.1f} deg at the lowest rate, {low_hz:.0f} Hz")


def ring360_verdict(result: dict) -> str:
    """The paper's ring360 figure is an upper bound ('< 5' deg): reproduced when the mean MAE is below it."""
    text = str((result.get("paper") or {}).get("mae_deg", "< 5"))
    bound, mean = _mean(text.replace("<", "")), _mean(result["mae_deg"])
    if bound is None:
        return "no paper figure to compare"
    if mean is None:
        return "not reproduced: nothing decoded"
    return "reproduced" if mean < bound else f"not reproduced: {mean:.2f} >= {bound:g} deg"


def _table_rows(results: dict[str, dict]) -> list[tuple[str, str, str, str, str]]:
    """(quantity, paper, ringc, reproduced, spec) rows: each names the spec its number was measured
    with (two experiments on two specs never share a row's meaning), and each paired test says
    which ring it favours beside the paper's claim."""
    rows = []
    if "ring360" in results:
        r = results["ring360"]
        m = r["mae_deg"]
        rows.append(("ring360 MAE", "< 5 deg", f"{_stat(m)} deg (n={m['n']})", _flagged(ring360_verdict(r), "ring360", r),
                     _spec(r)))
    for name, protocol, n_label, over in (("neck", "", "n={}", ""),
                                          ("neck_paper", ", paper protocol", "one trajectory, {} samples",
                                           ", over samples")):
        result = results.get(name, {})
        for regime, r in result.get("regimes", {}).items():
            paper = result["paper"][regime]
            for model in ("bounded", "unbounded"):
                m = r[model]
                rows.append((f"neck {regime}, {model}{protocol}", f"{paper[model]} deg",
                             f"{_stat(m)} deg ({n_label.format(m['n'])})", "-", _spec(result)))
            p = r["paired"]
            wilcoxon = f", {p['wilcoxon_p']:.3g} (Wilcoxon)" if "wilcoxon_p" in p else ""
            rows.append((f"neck {regime}, which ring is better{protocol}", paper_claim(paper),
                         f"{better(r['bounded'], r['unbounded'])} ({_stat_mean(r['bounded'])} vs "
                         f"{_stat_mean(r['unbounded'])} deg), p = {p['t_test_p']:.3g} (t){wilcoxon}{over}",
                         _flagged(neck_verdict(paper, r["bounded"], r["unbounded"], p), name, result), _spec(result)))
    if "neck3" in results:
        result = results["neck3"]
        for regime, r in result["regimes"].items():
            for joint, x in r["joints"].items():
                rows.append((f"neck3 {regime}, {joint}: bounded / unbounded", "-",
                             f"{_stat(x['bounded'])} / {_stat(x['unbounded'])} deg (n={x['bounded']['n']}): "
                             f"{better(x['bounded'], x['unbounded'])}, paired t p = {x['paired']['t_test_p']:.3g}",
                             "-", _spec(result)))
    for name, label in (("size", "size: MAE vs N"), ("size_paper", "size: MAE vs N, paper protocol")):
        if name in results:
            result = results[name]
            rows.append((label, result["paper"], ", ".join(
                f"N={r['neurons']}: {_stat(r['mae_deg']).split(' +-')[0]}" for r in result["per_size"]),
                _flagged(size_verdict(result), name, result), _spec(result)))
    if "rate" in results:
        rows.append(("rate: MAE vs peak rate", results["rate"]["paper"], ", ".join(
            f"{r['peak_rate_hz']['mean']:.0f} Hz: {r['mae_deg']['mean']:.1f}" for r in results["rate"]["per_drive"]),
            _flagged(rate_verdict(results["rate"]), "rate", results["rate"]), _spec(results["rate"])))
    return rows


def _spec(result: dict) -> str:
    return f"`{result.get('spec')}`"


def _stat_mean(m: dict) -> str:
    return "n/a" if _mean(m) is None else f"{_mean(m):.2f}"


def _flagged(verdict: str, name: str, result: dict) -> str:
    """A verdict of a short form says so: a smoke test reproduces nothing."""
    return verdict + " (short form)" if is_short_form(name, result) and verdict.startswith(("reproduced", "not")) \
        else verdict


MAX_RESULT_BYTES = 64 * 2**20


def _check_statistics(node, path: str, file: Path) -> None:
    """Every {mean, sd, n} record finite with n a count (a forged or broken file is refused, not
    rendered as NaN or n = -5)."""
    from ..errors import InputError

    if isinstance(node, dict):
        if {"mean", "n"} <= set(node):
            mean, sd, n = node.get("mean"), node.get("sd", 0.0), node.get("n")
            ok = (isinstance(n, int) and not isinstance(n, bool) and n >= 0
                  and all(x is None or (isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x))
                          for x in (mean, sd)))
            if not ok:
                raise InputError(f"{file}: {path}: expected a finite mean and sd and a count n >= 0 (got {node!r:.120})")
        for key, value in node.items():
            _check_statistics(value, f"{path}.{key}" if path else str(key), file)
    elif isinstance(node, list):
        for i, value in enumerate(node[:10000]):
            _check_statistics(value, f"{path}[{i}]", file)


def read_result(path: Path, name: str) -> dict:
    """One result file, strictly: UTF-8 JSON without NaN/Infinity, not nested without bound, an
    object naming its experiment, statistics finite (exit 2 with the file otherwise)."""
    from ..errors import InputError
    from ..fileio import read_input_text

    text = read_input_text(path, MAX_RESULT_BYTES, "a result file")

    def refuse(constant):
        raise ValueError(f"{constant} is not a number JSON allows")

    try:
        data = json.loads(text, parse_constant=refuse)
    except (ValueError, RecursionError) as exc:
        raise InputError(f"{path}: expected a result written by `ringc experiment {name}` (invalid JSON: "
                         f"{str(exc)[:200]})") from None
    if not isinstance(data, dict) or data.get("experiment") != name:
        raise InputError(f"{path}: expected a result of `ringc experiment {name}` (an object with "
                         f"\"experiment\": \"{name}\")")
    _check_statistics(data, "", path)
    return data


REPORTED = ("ring360", "neck", "neck_paper", "neck3", "size", "size_paper", "rate")
"""Every result file `ringc experiment NAME -o DIR` writes, in the report's order."""

FULL_FORM = {"ring360": (20, 1.0), "neck": (20, 12.0), "neck3": (20, 12.0), "size": (5, 12.0), "rate": (5, 12.0)}
"""(trials, seconds) of each experiment's full form: fewer or shorter runs are a smoke test, and the
report says so beside the paper's column."""


def _sources(result: dict) -> str:
    found = sorted({r.get("source") for r in result.get("regimes", {}).values() if isinstance(r, dict)} - {None})
    if "source" in result:
        found = [result["source"]]
    names = {"mujoco": "MuJoCo", "numpy": "NumPy (minimum-jerk, clipped)"}
    return ", ".join(names.get(f, str(f)) for f in found)


def _stat(m: dict) -> str:
    """mean +- sd of a statistics record; null (NaN when written: nothing decoded) says so."""
    if m.get("mean") is None:
        return "n/a (nothing decoded)"
    return f"{m['mean']:.2f} +- {m.get('sd') or 0.0:.2f}"


def _seconds(value) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def is_short_form(name: str, result: dict) -> bool:
    """Fewer trials or shorter runs than the experiment's full form (FULL_FORM)."""
    full = FULL_FORM.get(name)
    return bool(full) and (float(result.get("trials") or 0) < full[0] or float(result.get("duration_s") or 0) < full[1])


def run_settings(name: str, result: dict) -> str:
    """One line: spec, trials, seeds, duration, trajectory source, and a caveat for a short form."""
    seeds = result.get("seeds")
    if isinstance(seeds, list) and len(seeds) > 12:
        seeds = f"[{', '.join(map(str, seeds[:3]))}, ..., {', '.join(map(str, seeds[-3:]))}] ({len(seeds)} seeds)"
    parts = [f"spec `{result.get('spec')}`", f"{result.get('trials')} trial(s)", f"seeds {seeds}",
             f"{_seconds(result.get('duration_s'))} s per trial"]
    if _sources(result):
        parts.append(f"trajectories: {_sources(result)}")
    line = ", ".join(parts)
    full = FULL_FORM.get(name)
    if is_short_form(name, result):
        line += (f". **Short form** (the full form is {full[0]} trials of {full[1]:g} s): these numbers are a smoke "
                 "test, not comparable to the paper's column")
    return line


REPRODUCED_MEANS = (f"the same ring better as in the paper, and the same verdict of the paired t-test at p < {ALPHA:g} "
                    "(a difference where the paper found one, none where it found none); ring360: a mean MAE below the "
                    f"paper's bound; size: MAE at N = {SATURATED_BY[0]} at most {SATURATED_BY[2]:g} x the MAE at N = "
                    f"{SATURATED_BY[1]}; rate: the lowest MAE at {BEST_RATE_HZ[0]:g}-{BEST_RATE_HZ[1]:g} Hz and the "
                    "lowest rate worse. Each row names the spec its numbers come from.")


def report(directory: str | Path) -> list[Path]:
    """report.md and report.html from every <experiment>.json in directory."""
    d = Path(directory)
    results = {}
    for name in REPORTED:
        f = d / f"{name}.json"
        if f.is_file():
            results[name] = read_result(f, name)
    if not results:
        from ..errors import InputError

        raise InputError(f"{d}: expected results of `ringc experiment NAME -o {d}` (none of "
                         f"{', '.join(n + '.json' for n in REPORTED)})")
    rows, settings = [], {}
    for name, result in results.items():         # one file at a time, so an error names its file
        try:
            rows += _table_rows({name: result})
            settings[name] = run_settings(name, result)
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
            from ..errors import InputError

            raise InputError(f"{d / (name + '.json')}: expected a result written by `ringc experiment {name}` (a "
                             f"field is missing or of the wrong type: {type(exc).__name__}: {exc})") from None
    md = ["# ringc simulation study", "", f"reproduced: {REPRODUCED_MEANS}", "",
          "| quantity | paper | ringc | reproduced | ringc spec |", "| --- | --- | --- | --- | --- |"]
    md += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    body_html = []
    for name in results:
        md += ["", f"## {name}", "", settings[name]]
        body_html.append(f"<h2>{name}</h2><p>{html.escape(settings[name]).replace('**', '')}</p>")
        if (d / f"{name}.png").is_file():
            md.append(f"![{name}]({name}.png)")
            body_html.append(f'<img src="{name}.png" alt="{name}">')
    rows_html = "".join("<tr>" + "".join(f"<td>{html.escape(str(cell).replace('`', ''))}</td>" for cell in row) + "</tr>"
                        for row in rows)
    page = (f"<!doctype html><meta charset='utf-8'><title>ringc simulation study</title>"
            f"<h1>ringc simulation study</h1><p>reproduced: {html.escape(REPRODUCED_MEANS)}</p>"
            f"<table border=1 cellpadding=4><tr><th>quantity</th><th>paper</th><th>ringc</th><th>reproduced</th>"
            f"<th>ringc spec</th></tr>{rows_html}</table>{''.join(body_html)}")
    return [write_text(d / "report.md", "\n".join(md) + "\n"), write_text(d / "report.html", page + "\n")]
