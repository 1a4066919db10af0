"""The rules that decide whether each of the paper's claims holds: pure
functions of numbers, so that a verdict follows from the evidence alone and
tests can feed them hand-made inputs. RULES holds their text for the report;
each rule's docstring says the same in code terms.

Verdicts: "holds", "partly", "does not hold". Accuracies are shares in
[0, 1]; a tally is (correct, windows); intervals are 95 % Wilson intervals
over windows (a flight's windows are not independent, so they are
optimistic)."""

import math

HOLDS, PARTLY, FAILS = "holds", "partly", "does not hold"

PAPER_PRETRAIN_ACCURACY = 0.869   # claim 1
PRETRAIN_TOLERANCE = 0.05         # holds within 5 points below the paper (or above it)
PRETRAIN_PARTIAL_TOLERANCE = 0.15  # partly within 15 points below
FAST_GENERATIONS = 10             # claim 2
PRIVATE_FACTOR = 2.0              # claims 3, 6, 7: "near chance" is at most 2 × chance
CONVERGENCE_BAND = 0.10           # claim 4: within 10 % of the series' range of its final value
GENERALISE_SHARE = 0.8            # claim 6: the cross accuracy reaches 80 % of the target's own
NOISE_ROBUST = (0.25, 1.0)        # claim 7: σ² (m²) at which accuracy should hold
NOISE_DEGRADES = 4.0              # and where it should drop
NOISE_DROP = 0.10                 # a drop is more than 10 points with disjoint intervals
Z95 = 1.959963984540054

RULES = (
    (1, "holds when every run's held-out pretraining accuracy is at least %.1f %% − %g points (higher is fine); "
        "does not hold when every run's is more than %g points below; partly otherwise."
        % (100 * PAPER_PRETRAIN_ACCURACY, 100 * PRETRAIN_TOLERANCE, 100 * PRETRAIN_PARTIAL_TOLERANCE)),
    (2, "holds when in every run some flight of generation ≤ %d has F ≤ κ (the min-F champion's F ≤ κ by "
        "then); partly when some run reaches F ≤ κ at any generation; does not hold when none does."
        % FAST_GENERATIONS),
    (3, "a run flocks efficiently when its min-Υ champion's median F over fresh flights is ≤ κ, and privately "
        "when its final discriminator names the leader of those flights (index order, σ² = 0) in at most "
        "%g × chance of the windows. Holds when every run does both; partly when some run does; does not hold "
        "otherwise." % PRIVATE_FACTOR),
    (4, "a series settles at the first generation after which it stays within %g %% of its range of its final "
        "value (F as sign(F)·log10(1 + |F|), P as it is; population medians). Holds when P settles later than "
        "F in every run; partly in some; does not hold in none." % (100 * CONVERGENCE_BAND)),
    (5, "the online discriminator's held-out accuracy (each generation's new flights, judged before it trains "
        "on them) pooled over generations 1..G: holds when sine's is below line's and chevron's with disjoint "
        "intervals; partly when it is below at least one of them; does not hold otherwise."),
    (6, "D_line on the chevron champion's fresh flights and D_chevron on the line champion's (index order, "
        "σ² = 0): a direction generalises when its accuracy is at least %g × the target's own discriminator's "
        "and above %g × chance. Holds when both do; partly when one does; does not hold when neither does."
        % (GENERALISE_SHARE, PRIVATE_FACTOR)),
    (7, "the final discriminator on each run's min-Υ champion (index order), in runs where it is above %g × "
        "chance at σ² = 0: accuracy degrades at σ² when it drops more than %g points with disjoint intervals, "
        "else it is robust. Holds when every such run is robust at σ² %s and degrades at %g; does not hold "
        "when no run qualifies or none shows any part; partly otherwise."
        % (PRIVATE_FACTOR, 100 * NOISE_DROP, " and ".join("%g" % s for s in NOISE_ROBUST), NOISE_DEGRADES)),
)


def wilson(correct, n, z=Z95):
    """The Wilson score interval (lo, hi) of correct / n; NaNs for n = 0."""
    if n <= 0:
        return math.nan, math.nan
    p = correct / n
    d = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / d
    return max(0.0, centre - half), min(1.0, centre + half)


def disjoint(a, b):
    """Whether two intervals (lo, hi) do not overlap."""
    return a[1] < b[0] or b[1] < a[0]


def all_some_none(flags):
    """HOLDS when every flag is true, PARTLY when some is, FAILS otherwise
    (no flags: FAILS)."""
    flags = list(flags)
    if flags and all(flags):
        return HOLDS
    return PARTLY if any(flags) else FAILS


def rule_pretrain(accuracies, paper=PAPER_PRETRAIN_ACCURACY):
    """Claim 1 on every run's held-out accuracy."""
    if not accuracies:
        return FAILS
    if all(a >= paper - PRETRAIN_TOLERANCE for a in accuracies):
        return HOLDS
    if all(a < paper - PRETRAIN_PARTIAL_TOLERANCE for a in accuracies):
        return FAILS
    return PARTLY


def rule_fast_flocking(first_generations, limit=FAST_GENERATIONS):
    """Claim 2 on each run's first generation with F ≤ κ (None: never)."""
    if first_generations and all(g is not None and g <= limit for g in first_generations):
        return HOLDS
    return PARTLY if any(g is not None for g in first_generations) else FAILS


def is_private(accuracy, chance):
    return accuracy <= PRIVATE_FACTOR * chance


def rule_private_efficient(runs):
    """Claim 3 on [(median fresh F, κ, final D accuracy, chance)] per run."""
    both = [f <= kappa and is_private(acc, chance) for f, kappa, acc, chance in runs]
    if both and all(both):
        return HOLDS
    return PARTLY if any(both) else FAILS


def settle_generation(series, band=CONVERGENCE_BAND):
    """The first index after which every value stays within band × (max − min)
    of the last value (NaNs are left out); None for an empty series."""
    vals = [(g, v) for g, v in enumerate(series) if not math.isnan(v)]
    if not vals:
        return None
    final = vals[-1][1]
    tol = band * (max(v for _, v in vals) - min(v for _, v in vals))
    g_settled = vals[-1][0]
    for g, v in reversed(vals):
        if abs(v - final) > tol:
            break
        g_settled = g
    return g_settled


def symlog10(v):
    return math.copysign(math.log10(1.0 + abs(v)), v)


def rule_p_slower(pairs):
    """Claim 4 on [(F's settling generation, P's)] per run."""
    return all_some_none(f is not None and p is not None and p > f for f, p in pairs)


def rule_sine_harder(tallies):
    """Claim 5 on {trajectory: (correct, windows)} (line, sine, chevron)."""
    def acc(t):
        k, n = tallies[t]
        return k / n if n else math.nan
    others = [t for t in ("line", "chevron") if t in tallies]
    if "sine" not in tallies or not others:
        return FAILS
    sine_ci = wilson(*tallies["sine"])
    lower = [acc("sine") < acc(t) for t in others]
    clear = [acc("sine") < acc(t) and disjoint(sine_ci, wilson(*tallies[t])) for t in others]
    if all(clear):
        return HOLDS
    return PARTLY if any(lower) else FAILS


def generalises(cross, own, chance):
    """Whether a discriminator's accuracy on another class's flights (cross)
    reaches GENERALISE_SHARE of that class's own discriminator's and is
    above PRIVATE_FACTOR × chance."""
    return cross >= GENERALISE_SHARE * own and cross > PRIVATE_FACTOR * chance


def rule_generalise(line_on_chevron, chevron_on_chevron, chevron_on_line, line_on_line, chance):
    """Claim 6 on the four accuracies."""
    ok = [generalises(line_on_chevron, chevron_on_chevron, chance),
          generalises(chevron_on_line, line_on_line, chance)]
    return HOLDS if all(ok) else PARTLY if any(ok) else FAILS


def degrades(base, noisy):
    """Whether the tally `noisy` (correct, windows) is more than NOISE_DROP
    below `base` with disjoint intervals."""
    a, b = base[0] / base[1], noisy[0] / noisy[1]
    return a - b > NOISE_DROP and disjoint(wilson(*base), wilson(*noisy))


def noise_parts(tallies):
    """[robust at each NOISE_ROBUST σ², degrades at NOISE_DEGRADES] for one
    run's {σ²: (correct, windows)}; a σ² without a tally counts false."""
    base = tallies[0.0]
    parts = [s in tallies and not degrades(base, tallies[s]) for s in NOISE_ROBUST]
    return parts + [NOISE_DEGRADES in tallies and degrades(base, tallies[NOISE_DEGRADES])]


def noise_informative(tallies, chance):
    base = tallies.get(0.0)
    return base is not None and base[1] > 0 and base[0] / base[1] > PRIVATE_FACTOR * chance


def rule_noise(runs, chance):
    """Claim 7 on [{σ²: (correct, windows)}] per run."""
    parts = [noise_parts(t) for t in runs if noise_informative(t, chance)]
    if parts and all(all(p) for p in parts):
        return HOLDS
    return PARTLY if any(any(p) for p in parts) else FAILS
