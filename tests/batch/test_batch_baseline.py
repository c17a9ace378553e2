"""The baseline comparison on hand-made per-match numbers: a drop beyond the noise regresses,
a drop within it or a noisier run with the same mean does not."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mirosot_sim.batch.baseline import (
    KIND,
    VERSION,
    compare,
    compare_scenario,
    format_comparison,
    load_baseline,
)
from mirosot_sim.batch.signed_rank import signed_rank_less
from mirosot_sim.errors import InputError


def matches(
    goal_diffs: list[int],
    passed: list[int] | None = None,
    *,
    skid: list[float] | None = None,
    collisions: list[int] | None = None,
    failed: int = 0,
    first_seed: int = 0,
) -> list[dict[str, Any]]:
    n = len(goal_diffs)
    passed = passed if passed is not None else [1] * n
    skid = skid if skid is not None else [0.5] * n
    collisions = collisions if collisions is not None else [1] * n
    out = [
        {
            "seed": first_seed + i,
            "failed": False,
            "goals_for": max(d, 0),
            "goals_against": max(-d, 0),
            "expectations_passed": passed[i],
            "expectations_total": 1,
            "skid_time_s": skid[i],
            "collisions": collisions[i],
        }
        for i, d in enumerate(goal_diffs)
    ]
    out += [
        {
            "seed": first_seed + n + k,
            "failed": True,
            "goals_for": 0,
            "goals_against": 0,
            "expectations_passed": 0,
            "expectations_total": 0,
            "skid_time_s": 0.0,
            "collisions": 0,
        }
        for k in range(failed)
    ]
    return out


def by_metric(checks: Any) -> dict[str, Any]:
    return {c.metric: c for c in checks}


def test_the_same_numbers_do_not_regress() -> None:
    base = matches([1, 0, 1, 2, 0, 1, 1, 0], [1, 0, 1, 1, 0, 1, 1, 1])
    checks = by_metric(compare_scenario("s", base, base))
    assert not any(c.regressed for c in checks.values())
    assert checks["expectation pass rate"].p_value == 1.0  # no seed changed
    assert checks["goal difference"].p_value == 1.0  # every pair the same: surely no drop
    assert checks["goal difference"].test == "Wilcoxon signed-rank (8 seeds)"
    # other seeds: the unpaired tests, and equal numbers are nothing beyond chance
    other = by_metric(compare_scenario("s", base, matches([1, 0, 1, 2, 0, 1, 1, 0], first_seed=8)))
    assert 0.4 < other["goal difference"].p_value < 0.6
    assert other["goal difference"].test == "Mann-Whitney U (unpaired)"
    assert other["expectation pass rate"].test == "Fisher exact"


def test_pass_rate_down_beyond_noise_regresses_within_noise_does_not() -> None:
    base = matches([1] * 20, [1] * 18 + [0] * 2)  # 90 %
    slightly = matches([1] * 20, [1] * 16 + [0] * 4)  # 80 %: a lower number, within noise
    much = matches([1] * 20, [1] * 6 + [0] * 14)  # 30 %
    c_slight = by_metric(compare_scenario("s", base, slightly))["expectation pass rate"]
    c_much = by_metric(compare_scenario("s", base, much))["expectation pass rate"]
    assert c_slight.current < c_slight.baseline and not c_slight.regressed
    assert c_slight.p_value == pytest.approx(0.25)  # two seeds worse, none better: 1/4
    # paired: seeds 6-17 now fail, none recovered: the sign test's 2^-12
    assert c_much.regressed and c_much.p_value == pytest.approx(2.0**-12)
    assert c_much.test == "sign (McNemar exact)"
    assert (c_much.baseline, c_much.current) == (0.9, 0.3)
    # the same numbers on other seeds: Fisher's exact test
    much_elsewhere = matches([1] * 20, [1] * 6 + [0] * 14, first_seed=100)
    c_fisher = by_metric(compare_scenario("s", base, much_elsewhere))["expectation pass rate"]
    exact = sum(math.comb(20, x) * math.comb(20, 24 - x) for x in range(4, 7)) / math.comb(40, 24)
    assert c_fisher.regressed and c_fisher.p_value == pytest.approx(exact)
    assert c_fisher.p_value == pytest.approx(1.22e-4, rel=1e-2)


def test_goal_difference_down_beyond_its_interval_regresses() -> None:
    base = matches([1, 1, 2, 1, 0, 1, 1, 2, 1, 1])  # mean 1.1
    within = matches([1, 0, 2, 1, 0, 1, 1, 1, 1, 1])  # mean 0.9
    beyond = matches([0, -1, 0, 0, 1, 0, -1, 0, 0, 0])  # mean -0.1
    assert not by_metric(compare_scenario("s", base, within))["goal difference"].regressed
    c = by_metric(compare_scenario("s", base, beyond))["goal difference"]
    # per-seed changes -1 -2 -2 -1 1 -1 -2 -2 -1 -1: ranks 3.5 (the four -1 and the +1) and
    # 8.5 (the four -2); of the 1024 sign patterns 7 give the positive ranks 3.5 or less
    assert c.regressed and c.p_value == pytest.approx(7 / 1024)
    assert c.baseline == pytest.approx(1.1) and c.current == pytest.approx(-0.1)
    assert "seeds worse 9, better 1, same 0" in c.detail


def test_a_noisier_run_with_the_same_mean_is_no_regression() -> None:
    base = matches([1, 1, 1, 1, 1, 1, 1, 1, 1, 1])  # no spread at all
    noisy = matches([3, -1, 2, 0, 1, 1, 4, -2, 1, 1])  # mean 1.0, sd 1.8
    checks = by_metric(compare_scenario("s", base, noisy))
    assert checks["goal difference"].current == pytest.approx(1.0)
    assert not checks["goal difference"].regressed
    # changes 2 -2 1 -1 0 0 3 -3 0 0: symmetric, so at least half the sign patterns are as low
    assert checks["goal difference"].p_value == pytest.approx(0.5625)


def test_more_skid_and_collisions_regress_fewer_do_not() -> None:
    base = matches([0] * 8, skid=[0.4, 0.5, 0.6, 0.5, 0.4, 0.5, 0.6, 0.5])
    worse = matches([0] * 8, skid=[1.4, 1.5, 1.6, 1.5, 1.4, 1.5, 1.6, 1.5], collisions=[5] * 8)
    better = matches([0] * 8, skid=[0.0] * 8, collisions=[0] * 8)
    w = by_metric(compare_scenario("s", base, worse))
    assert w["wheel skid time"].regressed and w["robot collisions"].regressed
    assert "lower bound +" in w["wheel skid time"].detail  # the increase is surely > 0
    b = by_metric(compare_scenario("s", base, better))
    assert not b["wheel skid time"].regressed and not b["robot collisions"].regressed


def test_failures_count_against_completed_matches() -> None:
    base = matches([1] * 10)
    failing = matches([1] * 2, failed=8)
    c = by_metric(compare_scenario("s", base, failing))["completed matches"]
    assert (c.baseline, c.current) == (1.0, 0.2)
    assert c.regressed


def test_too_few_matches_are_not_tested() -> None:
    c = by_metric(compare_scenario("s", matches([1]), matches([0])))["goal difference"]
    assert c.p_value is None and not c.regressed


def test_compare_names_regressions_and_one_sided_scenarios() -> None:
    base = {"a": matches([1] * 10), "gone": matches([0] * 3)}
    cur = {"a": matches([0] * 10, [0] * 10), "new": matches([0] * 3)}
    comparison = compare(base, cur, alpha=0.01)
    names = {c.metric for c in comparison.regressions}
    assert names == {"expectation pass rate", "goal difference"}
    text = format_comparison(comparison)
    assert "REGRESSION: a: expectation pass rate; a: goal difference" in text
    assert "gone: in the baseline only" in text and "new: not in the baseline" in text
    assert format_comparison(compare(base, base)).endswith("no regression")


def _doc(scenarios: Any) -> dict[str, Any]:
    return {"kind": KIND, "version": VERSION, "scenarios": scenarios}


def test_load_baseline_reads_a_summary_and_rejects_others(tmp_path: Path) -> None:
    good = tmp_path / "base.json"
    good.write_text(json.dumps(_doc([{"scenario": "a", "per_match": matches([1, 0])}])))
    assert [m["seed"] for m in load_baseline(good)["a"]] == [0, 1]
    cases = {
        "missing.json": None,
        "notjson.json": "{",
        "other.json": json.dumps({"kind": "something else"}),
        "version.json": json.dumps({"kind": KIND, "version": 99, "scenarios": []}),
        "short.json": json.dumps(_doc([{"scenario": "a", "per_match": [{"seed": 0}]}])),
    }
    for name, text in cases.items():
        path = tmp_path / name
        if text is not None:
            path.write_text(text)
        with pytest.raises(InputError) as err:
            load_baseline(path)
        assert name in err.value.one_line()


def test_failures_pair_by_seed_too() -> None:
    base = matches([1] * 10, failed=0)
    cur = [dict(m) for m in base]
    for m in cur[:8]:
        m["failed"] = True
    c = by_metric(compare_scenario("s", base, cur))["completed matches"]
    assert c.test == "sign (McNemar exact)" and c.p_value == pytest.approx(2.0**-8)
    assert c.regressed


def planted(n: int, drop: float) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Per-seed goal differences that vary a lot from seed to seed (the seed's kick-offs, its
    noise), and a current run ``drop`` goals worse on almost every seed."""
    seed_effect = [3, -2, 1, 4, -1, 0, 2, -3, 1, 3][:n]
    wobble = [0, 1, 0, 0, 0, 0, 0, 1, 0, 0][:n]  # a seed or two not worse
    base = matches(seed_effect)
    cur = matches([g - drop + w for g, w in zip(seed_effect, wobble, strict=True)])
    return base, cur


@pytest.mark.parametrize("n", [9, 10])
def test_pairing_finds_a_planted_regression_the_unpaired_test_misses(n: int) -> None:
    """One goal per match worse on most seeds, hidden in a seed-to-seed spread of 2.3 goals
    (with 9 seeds, 7 of them worse and none better: p = 2^-7)."""
    base, cur = planted(n, 1)
    paired = by_metric(compare_scenario("s", base, cur))["goal difference"]
    unpaired_cur = [dict(m, seed=m["seed"] + 1000) for m in cur]  # same numbers, other seeds
    unpaired = by_metric(compare_scenario("s", base, unpaired_cur))["goal difference"]
    assert paired.regressed and paired.p_value < 0.01, paired.detail
    assert not unpaired.regressed and unpaired.p_value > 0.15, unpaired.detail
    assert unpaired.test == "Mann-Whitney U (unpaired)"


def test_an_ok_check_says_what_it_could_see_and_how_many_seeds_would_find_half_a_goal() -> None:
    base = matches([3, -2, 1, 4, -1, 0, 2, -3, 1, 3])
    cur = matches([3, -1, 1, 4, -1, -1, 2, -3, 1, 3])  # one seed up, one down: no change
    comparison = compare({"s": base}, {"s": cur}, alpha=0.01, detect=0.5)
    c = by_metric(comparison.checks)["goal difference"]
    assert not c.regressed and c.pairs == 10
    # per-seed changes: eight 0, one +1, one -1. A drop of just over half a goal makes the eight
    # and the -1 negative and leaves the +1 the smallest rank: p <= 2/1024 in most draws
    assert c.min_detectable == pytest.approx(0.5, abs=1e-3)
    assert c.seeds_needed == 14
    text = format_comparison(comparison)
    assert "14 seeds would find a drop of 0.5 goals per match" in text
    assert "finds a goal-difference drop of 0.5 or more" in text


def test_the_planted_case_of_issue_25_is_a_regression_at_alpha_001() -> None:
    """A team one robot down and aiming outside the post, 8 seeds of 60 s: the paired t-test
    said p = 0.0116 (no regression at 0.01); the signed-rank test says 7 of 7 moved seeds
    got worse, p = 2^-7."""
    base = matches([-1, -1, -1, 0, -3, -1, 0, -1])
    cur = matches([-2, -4, -10, -2, -7, -10, -1, -1])
    comparison = compare({"s": base}, {"s": cur}, alpha=0.01)
    c = by_metric(comparison.checks)["goal difference"]
    assert c.regressed and c.test == "Wilcoxon signed-rank (8 seeds)"
    assert c.p_value == pytest.approx(1 / 128)
    assert "seeds worse 7, better 0, same 1" in c.detail
    assert format_comparison(comparison).endswith("REGRESSION: s: goal difference")
    from mirosot_sim.batch.stats import paired_less

    old = paired_less([-1, -1, -1, 0, -3, -1, 0, -1], [-2, -4, -10, -2, -7, -10, -1, -1])
    assert old is not None and old.p_less == pytest.approx(0.0116, abs=5e-5)  # what t said


def test_the_recommended_seed_count_catches_half_a_goal() -> None:
    """A baseline of 10 seeds recommends a seed count; batches of that many seeds with a drop of
    0.5 goals per match are caught at about the promised 80 % (simulated per-seed numbers)."""
    rng = np.random.default_rng(2024)

    def run(seeds: range, shift: float) -> list[dict[str, Any]]:
        # a seed's own goal difference (sd 1.5) plus the match's noise on top (sd 0.6)
        effect = np.random.default_rng(list(seeds)).normal(0.8, 1.5, len(seeds))
        gd = np.rint(effect + shift + rng.normal(0.0, 0.6, len(seeds))).astype(int)
        return matches([int(g) for g in gd], first_seed=seeds.start)

    first = range(0, 10)
    check = by_metric(compare_scenario("s", run(first, 0.0), run(first, 0.0), 0.01, 0.5))
    n = check["goal difference"].seeds_needed
    assert n is not None and 20 <= n <= 150
    caught = 0
    trials = 200
    for k in range(trials):
        seeds = range(1000 + k * n, 1000 + (k + 1) * n)
        base, cur = run(seeds, 0.0), run(seeds, -0.5)
        # the check's verdict, without its power figures (this loop plays 200 checks)
        changes = [_gd(c) - _gd(b) for b, c in zip(base, cur, strict=True)]
        test = signed_rank_less(changes)
        caught += test is not None and test.p_less < 0.01
    assert caught / trials >= 0.7, n  # the figure is on the safe side: 199 of 200 at n = 85


def _gd(m: dict[str, Any]) -> int:
    return int(m["goals_for"]) - int(m["goals_against"])
