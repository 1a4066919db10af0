"""flock-plot: the paper's figures from privflock run directories.

Modules: schema (gene bounds, trajectory classes), rundir (reading and
validating a run directory), stats (box-plot statistics, histograms), output
(atomic files, CSV, figure style), figures (one function per figure), cli
(the command line and --follow).
"""
