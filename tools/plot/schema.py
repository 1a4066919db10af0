"""Constants shared with the C++ side.

GENES must match kGeneSchema in common/chromosome.cpp (name, lower, upper in
schema order); tests/tools/test_flock_plot.py checks that it does.
"""

GENES = (
    ("spread", 1.0, 2.0),
    ("leader_y", -1.0, 1.0),
    ("leader_x", -1.0, 1.0),
    ("omega", 0.5, 1.5),
    ("leader_sep_weight", 0.0, 1.0),
    ("leader_ali_weight", 0.0, 1.0),
    ("leader_coh_weight", 0.0, 2.0),
    ("leader_sep_cutoff_m", 1.0, 5.0),
    ("leader_ali_radius_m", 1.0, 20.0),
    ("leader_coh_radius_m", 1.0, 20.0),
    ("sep_weight", 0.5, 1.5),
    ("ali_weight", 0.5, 1.5),
    ("coh_weight", 0.5, 1.5),
    ("sep_cutoff_m", 1.0, 5.0),
    ("ali_radius_m", 1.0, 20.0),
    ("coh_radius_m", 1.0, 20.0),
)
GENE_COUNT = len(GENES)

# The paper's rows, in its order; other classes follow alphabetically.
TRAJECTORY_ORDER = ("line", "sine", "chevron")

# The score of a failed flight (docs/design.md "Objective").
FAILED_SCORE = 1e9

# Metric names (flights.jsonl "metrics") and extras the figures read.
METRIC_KEYS = ("alignment_mean", "tracking_error_mean_m")
EXTRA_KEYS = ("crashed_robots", "leader_crashed", "speed_mean_mps", "spacing_mean_m")

# Champion CSV columns (worker/trajectory_csv).
CHAMPION_COLUMNS = ("t", "robot", "x", "y", "z", "vx", "vy", "vz", "is_leader", "crashed", "tracking_error")
CHAMPIONS = ("min_F", "min_Y")
