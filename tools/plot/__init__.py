"""flock-plot: the paper's figures from privflock run directories.

Modules: schema (gene bounds, trajectory classes), rundir (reading and
validating a run directory), stats (box-plot statistics, histograms), output
(atomic files, CSV, figure style), figures/ (one module per family of
figures, the registry in its __init__), cli
(the command line and --follow).
"""
