# Process-level integration tests (real processes, private network namespace).
