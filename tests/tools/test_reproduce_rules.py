#!/usr/bin/python3
"""The reproduction report's verdict rules (tools/reproduce/rules.py) on
hand-made numbers: each claim's rule gives holds, partly and does not hold
where its documented text says it should, and the Wilson interval matches
flock-eval's."""

import math
import os
import sys
import unittest

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(SOURCE, "tools"))

from reproduce import rules  # noqa: E402
from reproduce.rules import FAILS, HOLDS, PARTLY  # noqa: E402

CHANCE = 1.0 / 9


class Wilson(unittest.TestCase):
    def test_matches_flock_eval(self):
        # flock-eval's interval for 92 of 630 windows (a champions report).
        lo, hi = rules.wilson(92, 630)
        self.assertAlmostEqual(lo, 0.12060168949736065, places=12)
        self.assertAlmostEqual(hi, 0.17575232175678823, places=12)

    def test_edges(self):
        self.assertAlmostEqual(rules.wilson(10, 10)[1], 1.0, places=12)
        self.assertAlmostEqual(rules.wilson(0, 10)[0], 0.0, places=12)
        self.assertTrue(all(math.isnan(x) for x in rules.wilson(0, 0)))


class Pretrain(unittest.TestCase):
    def test_at_or_above_the_paper_holds(self):
        self.assertEqual(rules.rule_pretrain([0.911, 0.911, 0.911]), HOLDS)
        self.assertEqual(rules.rule_pretrain([0.83]), HOLDS)  # within 5 points below

    def test_some_well_below_is_partly(self):
        self.assertEqual(rules.rule_pretrain([0.91, 0.78]), PARTLY)

    def test_far_below_does_not_hold(self):
        self.assertEqual(rules.rule_pretrain([0.5, 0.6, 0.7]), FAILS)
        self.assertEqual(rules.rule_pretrain([]), FAILS)


class FastFlocking(unittest.TestCase):
    def test_every_run_by_generation_10_holds(self):
        self.assertEqual(rules.rule_fast_flocking([0, 4, 10]), HOLDS)

    def test_late_or_some_runs_is_partly(self):
        self.assertEqual(rules.rule_fast_flocking([2, None, None]), PARTLY)
        self.assertEqual(rules.rule_fast_flocking([11, 30, 12]), PARTLY)

    def test_never_does_not_hold(self):
        self.assertEqual(rules.rule_fast_flocking([None, None, None]), FAILS)


class PrivateEfficient(unittest.TestCase):
    good = (0.5, 1.0, 0.15, CHANCE)       # F ≤ κ, accuracy ≤ 2 × chance
    leaky = (0.5, 1.0, 0.98, CHANCE)      # flocks, names the leader
    clumsy = (4.0, 1.0, 0.10, CHANCE)     # private, does not flock

    def test_every_run_both_holds(self):
        self.assertEqual(rules.rule_private_efficient([self.good] * 3), HOLDS)

    def test_some_run_both_is_partly(self):
        self.assertEqual(rules.rule_private_efficient([self.good, self.leaky, self.clumsy]), PARTLY)

    def test_no_run_both_does_not_hold(self):
        # The paper-size runs' shape: one flocks but leaks, two neither flock nor hide.
        self.assertEqual(rules.rule_private_efficient([self.leaky, self.clumsy, (4.2, 1.0, 1.0, CHANCE)]), FAILS)

    def test_private_bound_is_two_times_chance(self):
        self.assertTrue(rules.is_private(2 * CHANCE, CHANCE))
        self.assertFalse(rules.is_private(2 * CHANCE + 1e-9, CHANCE))


class Settling(unittest.TestCase):
    def test_settles_when_it_stays_in_the_band(self):
        self.assertEqual(rules.settle_generation([10, 5, 1.5, 1, 1.2, 1]), 2)

    def test_constant_series_settles_at_once(self):
        self.assertEqual(rules.settle_generation([3, 3, 3]), 0)

    def test_late_excursion_counts(self):
        self.assertEqual(rules.settle_generation([0, 1, 1, 1, 0, 1]), 5)

    def test_nans_are_left_out(self):
        self.assertEqual(rules.settle_generation([math.nan, 10, 1, math.nan, 1]), 2)
        self.assertIsNone(rules.settle_generation([math.nan]))

    def test_p_slower(self):
        self.assertEqual(rules.rule_p_slower([(2, 6), (8, 43), (2, 5)]), HOLDS)
        self.assertEqual(rules.rule_p_slower([(2, 6), (8, 3), (2, 2)]), PARTLY)
        self.assertEqual(rules.rule_p_slower([(9, 3), (4, 4), (None, 5)]), FAILS)


class SineHarder(unittest.TestCase):
    def test_clearly_lowest_holds(self):
        self.assertEqual(rules.rule_sine_harder({"line": (960, 1000), "sine": (880, 1000),
                                                 "chevron": (960, 1000)}), HOLDS)

    def test_lowest_within_the_intervals_is_partly(self):
        self.assertEqual(rules.rule_sine_harder({"line": (890, 1000), "sine": (880, 1000),
                                                 "chevron": (960, 1000)}), PARTLY)

    def test_highest_does_not_hold(self):
        self.assertEqual(rules.rule_sine_harder({"line": (500, 1000), "sine": (880, 1000),
                                                 "chevron": (600, 1000)}), FAILS)


class Generalise(unittest.TestCase):
    def test_both_directions_hold(self):
        self.assertEqual(rules.rule_generalise(0.9, 1.0, 0.85, 1.0, CHANCE), HOLDS)

    def test_one_direction_is_partly(self):
        self.assertEqual(rules.rule_generalise(0.9, 1.0, 0.3, 1.0, CHANCE), PARTLY)

    def test_neither_does_not_hold(self):
        self.assertEqual(rules.rule_generalise(0.2, 1.0, 0.1, 1.0, CHANCE), FAILS)

    def test_near_chance_is_not_generalising(self):
        # 80 % of a weak own accuracy is still not above 2 × chance.
        self.assertEqual(rules.rule_generalise(0.2, 0.22, 0.2, 0.22, CHANCE), FAILS)


class Noise(unittest.TestCase):
    paper = {0.0: (900, 1000), 0.25: (890, 1000), 1.0: (860, 1000), 4.0: (500, 1000)}
    flat = {0.0: (1000, 1000), 0.25: (1000, 1000), 1.0: (1000, 1000), 4.0: (1000, 1000)}
    chance_only = {0.0: (110, 1000), 0.25: (100, 1000), 1.0: (120, 1000), 4.0: (110, 1000)}
    fragile = {0.0: (900, 1000), 0.25: (600, 1000), 1.0: (400, 1000), 4.0: (300, 1000)}

    def test_the_papers_pattern_holds(self):
        self.assertEqual(rules.rule_noise([self.paper, self.paper, self.chance_only], CHANCE), HOLDS)

    def test_robust_but_not_degrading_is_partly(self):
        self.assertEqual(rules.rule_noise([self.paper, self.flat], CHANCE), PARTLY)

    def test_fragile_degrades_early_still_partly(self):
        self.assertEqual(rules.noise_parts(self.fragile), [False, False, True])
        self.assertEqual(rules.rule_noise([self.fragile], CHANCE), PARTLY)

    def test_nothing_above_chance_does_not_hold(self):
        self.assertEqual(rules.rule_noise([self.chance_only] * 3, CHANCE), FAILS)

    def test_a_small_drop_with_overlapping_intervals_is_robust(self):
        self.assertFalse(rules.degrades((900, 1000), (850, 1000)))  # 5 points
        self.assertFalse(rules.degrades((9, 10), (7, 10)))          # 20 points, but the intervals overlap
        self.assertTrue(rules.degrades((900, 1000), (790, 1000)))   # 11 points, disjoint intervals


class RuleTexts(unittest.TestCase):
    def test_one_rule_per_claim(self):
        self.assertEqual([k for k, _ in rules.RULES], list(range(1, 8)))
        self.assertIn("86.9 %", rules.RULES[0][1])


if __name__ == "__main__":
    unittest.main(verbosity=1)
