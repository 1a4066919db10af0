# Command-line tools: flock-sim, flock-disc.
