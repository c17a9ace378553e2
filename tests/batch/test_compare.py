"""``mirosot-sim compare``: pairs with the sides swapped, a gauntlet, the figures of a pair, the
sequential test's verdict whatever the number of jobs, the CLI's exit status, JSON and report."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from mirosot_sim.batch.compare_report import render_compare_report
from mirosot_sim.batch.executors import LocalExecutor
from mirosot_sim.batch.headtohead import load_entry, make_pairs, pair_outcome, run_compare
from mirosot_sim.batch.sprt import H1, Sprt
from mirosot_sim.cli import main

ROOT = Path(__file__).resolve().parents[2]
KICKOFF = str(ROOT / "scenarios" / "kickoff_3v3.yaml")
SAME = "examples.weaker_default:SameAsDefault"


def test_each_seed_is_played_twice_with_the_sides_swapped() -> None:
    entry = load_entry(KICKOFF, (), 5.0)
    pairs = make_pairs(entry, range(3, 5), "strikers", "default")
    assert [p.seed for p in pairs] == [3, 4]
    first = pairs[0]
    assert [dict(j.teams) for j in first.jobs] == [
        {"home": "strikers", "away": "default"},
        {"home": "default", "away": "strikers"},
    ]
    assert {j.seed for j in first.jobs} == {3}  # the same seed: the same noise and coin
    # the same strategy on both sides still gives two matches with their own keys
    same = make_pairs(entry, range(1), "default", "default")[0]
    assert len({j.key for j in same.jobs}) == 2
    gauntlet = make_pairs(entry, range(2), "strikers", "default", ["idle", "keeper_and_strikers"])
    assert [(p.seed, p.opponent) for p in gauntlet] == [
        (0, "idle"),
        (0, "keeper_and_strikers"),
        (1, "idle"),
        (1, "keeper_and_strikers"),
    ]
    assert [dict(j.teams) for j in gauntlet[0].jobs] == [
        {"home": "strikers", "away": "idle"},
        {"home": "idle", "away": "strikers"},
        {"home": "default", "away": "idle"},
        {"home": "idle", "away": "default"},
    ]


def _rec(home: int, away: int) -> dict[str, Any]:
    return {"status": "ok", "score": {"home": home, "away": away}, "event_counts": {}}


def test_a_pairs_figures_are_the_new_teams_side_of_both_matches() -> None:
    entry = load_entry(KICKOFF, (), 5.0)
    pair = make_pairs(entry, range(1), "strikers", "default")[0]
    # new at home wins 2-0, then new away loses 3-1 (home 3, away 1)
    out = pair_outcome(pair, [_rec(2, 0), _rec(3, 1)])
    assert out["x"] == 0.0 and out["new"]["points"] == 3 and out["old"]["points"] == 3
    out = pair_outcome(pair, [_rec(0, 1), _rec(1, 0)])  # new loses both by one
    assert out["x"] == -1.0 and out["new"]["points"] == 0 and out["old"]["points"] == 6
    assert out["new"]["score"] == 0.0 and out["old"]["losses"] == 0
    g = make_pairs(entry, range(1), "strikers", "default", ["idle"])[0]
    # new: 1-0 at home, 0-0 away (x new +0.5); old: 3-0 at home, 0-1 away (old +2.0)
    out = pair_outcome(g, [_rec(1, 0), _rec(0, 0), _rec(3, 0), _rec(0, 1)])
    assert out["x"] == pytest.approx(0.5 - 2.0)
    failed = pair_outcome(pair, [_rec(1, 0), {"status": "failed", "score": None, "error": "x"}])
    assert failed["failed"] and "x" not in failed


def test_the_sequential_verdict_is_the_same_for_any_number_of_jobs(tmp_path: Path) -> None:
    """A team that stands still against the default team over 8 s matches: the SPRT accepts
    "half a goal worse" at the same pair with one job and with two; the matches in flight at the
    decision are recorded but come after it."""
    runs = {}
    for jobs in (2, 1):
        runs[jobs] = run_compare(
            KICKOFF,
            new="idle",
            old="default",
            seeds=range(0, 30),
            executor=LocalExecutor(jobs),
            out_dir=tmp_path / f"jobs{jobs}",
            duration_s=8.0,
            test=Sprt(0.0, -0.5),
            max_matches=60,
            progress=False,
        )
    one, two = runs[1], runs[2]
    assert one.sprt is not None and two.sprt is not None
    assert one.sprt.decision == two.sprt.decision == H1
    assert one.sprt.at == two.sprt.at and one.sprt.history == two.sprt.history
    assert one.worse and two.worse
    used = [p for p in two.document["pairs"] if not p["after_decision"]]
    assert len(used) == two.sprt.at
    assert two.document["estimate"] == one.document["estimate"]
    assert two.document["verdict"].startswith("new is worse")
    lines = (tmp_path / "jobs2" / "results.jsonl").read_text().splitlines()
    assert len(lines) == two.document["matches"] >= 2 * two.sprt.at
    # the CLI on those results (--resume: nothing to play): exit 1, JSON, report
    out = tmp_path / "jobs2"
    report = tmp_path / "compare.html"
    argv = [
        "compare",
        KICKOFF,
        "--new",
        "idle",
        "--old",
        "default",
        "--sprt",
        "0,-0.5",
        "--duration",
        "8",
        "--max-matches",
        "60",
        "--seeds",
        "0:30",
        "--jobs",
        "1",
        "--out",
        str(out),
        "--resume",
        "--report",
        str(report),
    ]
    assert main(argv) == 1
    assert main([*argv, "--json"]) == 1
    doc = json.loads((out / "compare.json").read_text())
    assert doc["played"] == 0 and doc["sprt"]["decision"] == H1
    html = report.read_text()
    assert html.count("data-llr=") == len(doc["sprt"]["llr"])
    assert 'data-verdict="regressed"' in html and "log-likelihood ratio" in html


def test_an_identical_copy_is_no_worse(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = [
        "compare",
        KICKOFF,
        "--new",
        SAME,
        "--old",
        "default",
        "--seeds",
        "0:2",
        "--duration",
        "3",
        "--jobs",
        "2",
        "--out",
        str(tmp_path),
        "--json",
    ]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p["x"] for p in doc["pairs"]] == [0.0, 0.0]  # two mirrored matches a seed
    assert doc["direction"] == 0 and doc["verdict"].startswith("no difference")
    assert doc["totals"]["new"]["points"] == doc["totals"]["old"]["points"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--new", "nosuch"], "--new: unknown strategy 'nosuch'"),
        (["--new", "default", "--opponent", "nomodule_x:Team"], "--opponent: cannot import"),
        (["--new", "default", "--sprt", "0,0"], "two different finite numbers"),
        (["--new", "default", "--sprt", "half"], "--sprt must be D0,D1"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(
    extra: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["compare", KICKOFF, "--old", "default", "--out", str(tmp_path), *extra]
    with pytest.raises(SystemExit) as stop:
        status = main(argv)
        raise SystemExit(status)
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_the_report_draws_the_bounds_and_every_pair() -> None:
    doc = {
        "scenario": "s",
        "new": "a",
        "old": "b",
        "opponents": [],
        "design": "sprt",
        "seeds": [0, 3],
        "matches": 6,
        "played": 6,
        "kept": 0,
        "failures": 0,
        "backend": "local",
        "wall_time_s": 1.0,
        "direction": 0,
        "verdict": "no difference as large as 0.5 goals a match found",
        "estimate": {"pairs": 0},
        "totals": {},
        "sprt": {
            "d0": 0.0,
            "d1": -0.5,
            "alpha": 0.05,
            "beta": 0.05,
            "lower": -2.944,
            "upper": 2.944,
            "decision": "H0",
            "at_pairs": 3,
            "llr": [-1.0, -2.0, -3.0],
            "max_matches": 100,
        },
        "pairs": [
            {
                "index": i,
                "seed": i,
                "opponent": None,
                "failed": False,
                "after_decision": False,
                "x": 0.0,
                "llr": -1.0 - i,
                "new": {"points": 2},
                "old": {"points": 2},
                "matches": [{"home": "new", "away": "old", "score": {"home": 0, "away": 0}}],
            }
            for i in range(3)
        ],
    }
    html = render_compare_report(doc, ["mirosot-sim", "compare"])
    assert html.count("data-llr=") == 3 and html.count("data-bound=") == 3
    assert html.count('data-x="0"') == 3 and ">pairs<" in html and ">LLR<" in html
    assert "<script" not in html and 'data-verdict="none"' in html


def _outcome(x: float, seed: int) -> dict[str, Any]:
    score = 0.0 if x < 0 else (1.0 if x > 0 else 0.5)
    team = {"matches": 2, "score": score}
    other = {"matches": 2, "score": 1.0 - score}
    return {"x": x, "opponent": None, "seed": seed, "new": team, "old": other}


def test_the_fixed_design_says_worse_better_or_what_it_could_see() -> None:
    from mirosot_sim.batch.headtohead import estimate, fixed_verdict

    worse = estimate(
        [_outcome(v, i) for i, v in enumerate([-1, -2, -1, -0.5, -1, -3, -1, 0])], 0.05
    )
    text, direction = fixed_verdict(worse, 0.05)
    assert direction == -1 and text.startswith("new is worse by 1.19 +- ")
    assert worse["p_worse"] == pytest.approx(1 / 128) and worse["elo"] < -300
    better = estimate([_outcome(-v, i) for i, v in enumerate([-1, -2, -1, -1, -1, -3])], 0.05)
    assert fixed_verdict(better, 0.05)[1] == 1
    even = estimate(
        [_outcome(v, i) for i, v in enumerate([0.5, -0.5, 0, 1, -1, 0, 0.5, -0.5])], 0.05
    )
    text, direction = fixed_verdict(even, 0.05)
    assert direction == 0 and text.startswith("no difference larger than ")
    assert even["ci95"][0] < 0 < even["ci95"][1] and even["elo"] == pytest.approx(0.0)
    few = estimate([_outcome(0, i) for i in range(3)], 0.05)
    assert "too few" in fixed_verdict(few, 0.05)[0]
